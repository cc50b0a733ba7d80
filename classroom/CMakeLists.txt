# classroom: several cabs in one world and the instructor station over them, on Cyclone DDS
# (classroom.idl, compiled by idlc). cabsim_classroom depends on sim/core only; what it adds to a
# session is cabsim_classroom_part; the station's subcommand (cli.cpp) serves its page on the
# console's server, so it is built with the console room (without it, `cabsim classroom` says so).
find_package(CycloneDDS REQUIRED)
idlc_generate(TARGET cabsim_classroom_idl FILES classroom.idl)

add_library(cabsim_classroom samples.cpp dds_link.cpp dead_reckoning.cpp station.cpp)
target_link_libraries(cabsim_classroom PUBLIC cabsim_core nlohmann_json::nlohmann_json PRIVATE cabsim_classroom_idl CycloneDDS::ddsc)

add_library(cabsim_classroom_part session_part.cpp peers.cpp cli.cpp)
target_link_libraries(cabsim_classroom_part PUBLIC cabsim_session PRIVATE cabsim_classroom CLI11::CLI11)
if(TARGET cabsim_console)
  target_link_libraries(cabsim_classroom_part PRIVATE cabsim_console)
  target_compile_definitions(cabsim_classroom_part PRIVATE CABSIM_CLASSROOM_STATION)
endif()
