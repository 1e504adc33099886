skytrack_add_module(NAME control
  SOURCES
    src/commands.cpp
    src/gimbal_controller.cpp
    src/tracking_strategy.cpp
    src/following_controller.cpp
    src/lost_behaviour.cpp
    src/target_follower.cpp
    src/setpoint_shaper.cpp
  PUBLIC_DEPS skytrack::core skytrack::estimation Eigen3::Eigen
)

skytrack_add_test(NAME control_test
  SOURCES
    test/commands_test.cpp
    test/gimbal_controller_test.cpp
    test/tracking_strategy_test.cpp
    test/following_controller_test.cpp
    test/lost_behaviour_test.cpp
    test/target_follower_test.cpp
    test/setpoint_shaper_test.cpp
  DEPS skytrack::control)
