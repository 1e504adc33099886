add_subdirectory(skytrack)
