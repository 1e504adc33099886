# add_subdirectory(skytrack)  # enabled once the app exists
