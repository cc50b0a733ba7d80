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
