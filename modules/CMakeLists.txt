# One folder and target per module. Dependencies point one way:
#   core <- io, detection <- vision <- tinydrone <- eval
#   core <- estimation <- control <- sim
#   core <- servo (seed 003's visual servoing laws and delay measurement, pure)
#   vision, estimation, control <- pipeline <- onboard (the runner; io for videos)
#   core <- mavlink (the MAVLink 2 codec, generated from third_party/mavlink)
#   onboard, mavlink <- autopilot (PX4/ArduPilot as a VehicleLink)
#   onboard, sim <- closed_loop (the simulator adapters) <- apps
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(detection)
add_subdirectory(vision)
add_subdirectory(tinydrone)
add_subdirectory(eval)
add_subdirectory(estimation)
add_subdirectory(control)
add_subdirectory(servo)
add_subdirectory(sim)
add_subdirectory(pipeline)
add_subdirectory(onboard)
add_subdirectory(mavlink)
add_subdirectory(autopilot)
