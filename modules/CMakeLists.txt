# Dependencies point one way:
#   core <- io, detection <- vision <- tinydrone <- eval
#   core <- estimation <- control <- sim; vision, control, estimation <- pipeline <- apps
# While modules are being added in parallel, a folder is included once it has its CMakeLists.txt.
foreach(module core io detection vision tinydrone eval estimation control sim pipeline)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
