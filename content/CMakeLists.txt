# Shipped vehicles, terrains and scenarios (data), and the generator of the default training ground.
add_library(cabsim_content INTERFACE)
target_compile_definitions(cabsim_content INTERFACE CABSIM_CONTENT_DIR="${CMAKE_CURRENT_SOURCE_DIR}")

add_executable(generate_training_ground terrains/generate_training_ground.cpp)
target_link_libraries(generate_training_ground PRIVATE cabsim_terrain)
