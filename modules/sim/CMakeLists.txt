# Headless OpenGL through EGL (Mesa surfaceless / llvmpipe here; see src/renderer.cpp). GLOBAL so that the
# apps linking skytrack::sim see the imported targets.
find_package(OpenGL REQUIRED COMPONENTS EGL OpenGL GLOBAL)

skytrack_add_module(NAME sim
  SOURCES
    src/lti.cpp
    src/vehicle.cpp
    src/quadrotor.cpp
    src/ardrone.cpp
    src/gimbal.cpp
    src/mesh.cpp
    src/renderer.cpp
    src/ground_raster.cpp
    src/world.cpp
    src/target.cpp
    src/camera_sensor.cpp
    src/sensors.cpp
    src/scenario.cpp
    src/simulator.cpp
  PUBLIC_DEPS skytrack::core opencv_core
  PRIVATE_DEPS skytrack::estimation OpenGL::EGL OpenGL::OpenGL opencv_imgproc opencv_imgcodecs
)

# The fused noise pass (src/camera_sensor.cpp) is compiled for several instruction sets; without FMA
# contraction they give the same bytes, and without errno its square roots vectorise.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(src/camera_sensor.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno")
endif()

skytrack_add_test(NAME sim_vehicle_test
  SOURCES test/lti_test.cpp test/vehicle_test.cpp test/gimbal_test.cpp
  DEPS skytrack::sim)

skytrack_add_test(NAME sim_render_test
  SOURCES test/renderer_test.cpp
  DEPS skytrack::sim opencv_imgproc)

skytrack_add_benchmark(NAME sim_bench
  SOURCES bench/sim_bench.cpp
  DEPS skytrack::sim)

skytrack_add_test(NAME sim_test
  SOURCES test/scenario_test.cpp test/simulator_test.cpp test/camera_sensor_test.cpp test/target_test.cpp test/mesh_test.cpp
    test/ground_texture_test.cpp
  DEPS skytrack::sim opencv_imgproc opencv_imgcodecs yaml-cpp)
