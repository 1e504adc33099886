# Dependencies point one way: core <- io, vision <- eval <- apps.
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(vision)
