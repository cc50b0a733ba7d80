# GLSL sources, used by render/ at run time from this folder.
add_library(cabsim_shaders INTERFACE)
target_compile_definitions(cabsim_shaders INTERFACE CABSIM_SHADER_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
