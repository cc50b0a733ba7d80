# tests of classroom/: dead reckoning and the samples' checks (pure), the DDS link between two
# participants in one process on the loopback interface, the peer table inside a real session,
# and three cab processes in one classroom (classroom_cabs.sh).
add_executable(classroom_tests test_dead_reckoning.cpp test_samples.cpp test_link.cpp test_peers.cpp)
target_link_libraries(classroom_tests PRIVATE cabsim_classroom cabsim_classroom_part cabsim_session GTest::gtest_main)
target_include_directories(classroom_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(classroom_tests DISCOVERY_TIMEOUT 30)
# The link's tests wait for DDS discovery (seconds, wall clock).
cabsim_run_serial(classroom_tests ClassroomLink.TwoParticipantsExchangeEveryTopic)

add_test(NAME cli.classroom_cabs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/classroom_cabs.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.classroom_cabs PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)

# The instructor station: the roster fed by hand (pure) and one Station over loopback DDS.
add_executable(classroom_station_tests test_station.cpp)
target_link_libraries(classroom_station_tests PRIVATE cabsim_classroom GTest::gtest_main)
target_include_directories(classroom_station_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(classroom_station_tests DISCOVERY_TIMEOUT 30)
cabsim_run_serial(classroom_station_tests Station.HearsACabAndCommandsIt)

# The station and two real-time cabs on loopback (station_cli.sh): serial, it times staleness.
add_test(NAME cli.classroom_station COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/station_cli.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.classroom_station PROPERTIES TIMEOUT 180 RUN_SERIAL TRUE)

# The station's page in Debian's chromium (playwright-core from tests/console's node_modules),
# against the station and two real-time cabs: serial (real time, DDS discovery).
find_program(CABSIM_NODE node)
if(CABSIM_NODE)
  add_test(NAME classroom_station_browser COMMAND ${CABSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/station_browser.mjs $<TARGET_FILE:cabsim>
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(classroom_station_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180 RUN_SERIAL TRUE)
endif()
