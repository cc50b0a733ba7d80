# Shipped vehicles, terrains and scenarios (data, installed by cmake/package.cmake), and the
# generator of the default training ground.

add_executable(generate_training_ground terrains/generate_training_ground.cpp)
target_link_libraries(generate_training_ground PRIVATE cabsim_terrain)
