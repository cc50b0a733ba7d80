# tests of dis/: the PDU, geodesy, dead reckoning, the send thresholds and the entity table
# (pure), and the terrain file's [georeference] that places the world on the Earth.
add_executable(dis_tests test_dis.cpp test_georeference.cpp)
target_link_libraries(dis_tests PRIVATE cabsim_dis cabsim_terrain GTest::gtest_main)
target_include_directories(dis_tests PRIVATE ${PROJECT_SOURCE_DIR})
gtest_discover_tests(dis_tests DISCOVERY_TIMEOUT 30)

# A cab on loopback beside another simulator (dis_peer.py), its PDUs read by tshark: real time.
add_test(NAME cli.dis COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/dis_cli.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.dis PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
