add_executable(cabsim main.cpp session_commands.cpp rooms.cpp bench_command.cpp)
target_link_libraries(cabsim PRIVATE cabsim_core cabsim_session CLI11::CLI11)
# Every room library that this build has is linked with its session part and announced to the
# code (CABSIM_WITH_<ROOM>, read by rooms.cpp and the bench), so a developer build that leaves a
# room out (-DCABSIM_SKIP_ROOMS) still links.
foreach(room terrain vehicle session ${CABSIM_OPTIONAL_ROOMS} ig)
  if(TARGET cabsim_${room})
    target_link_libraries(cabsim PRIVATE cabsim_${room})
    if(TARGET cabsim_${room}_part)
      target_link_libraries(cabsim PRIVATE cabsim_${room}_part)
    endif()
    string(TOUPPER ${room} ROOM)
    target_compile_definitions(cabsim PRIVATE CABSIM_WITH_${ROOM})
  endif()
endforeach()
set_target_properties(cabsim PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
