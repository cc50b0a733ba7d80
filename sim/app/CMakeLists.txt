add_executable(cabsim main.cpp session_commands.cpp)
target_link_libraries(cabsim PRIVATE cabsim_core CLI11::CLI11)
# Every room library that exists is linked; each contributes its subcommands (main.cpp).
foreach(room cabsim_terrain cabsim_vehicle cabsim_session cabsim_console cabsim_motion cabsim_cab_io cabsim_render cabsim_calibration)
  if(TARGET ${room})
    target_link_libraries(cabsim PRIVATE ${room})
  endif()
endforeach()
set_target_properties(cabsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
