add_library(cabsim_core
  error.cpp input_file.cpp config.cpp signals.cpp clock.cpp pacer.cpp game_manager.cpp driver_input.cpp paths.cpp cli_support.cpp
  text_file.cpp output_file.cpp csv_table.cpp scripted_inputs.cpp)
target_include_directories(cabsim_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(cabsim_core PUBLIC tomlplusplus::tomlplusplus Eigen3::Eigen Boost::headers Threads::Threads ${CMAKE_DL_LIBS})
# Linked into the shared C API library (libcabsim_vehicle_c.so), so built position-independent.
set_target_properties(cabsim_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
