add_executable(cabsim main.cpp session_commands.cpp bench_command.cpp)
target_link_libraries(cabsim PRIVATE cabsim_core cabsim_session CLI11::CLI11)
# Every room library that this build has is linked and announced to the code (CABSIM_WITH_<ROOM>),
# so a developer build that leaves a room out (-DCABSIM_SKIP_ROOMS) still links.
foreach(room terrain vehicle session console motion cab_io render sound calibration)
  if(TARGET cabsim_${room})
    target_link_libraries(cabsim PRIVATE cabsim_${room})
    string(TOUPPER ${room} ROOM)
    target_compile_definitions(cabsim PRIVATE CABSIM_WITH_${ROOM})
  endif()
endforeach()
set_target_properties(cabsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
