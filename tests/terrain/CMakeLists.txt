add_executable(terrain_tests test_heightmap.cpp)
target_link_libraries(terrain_tests PRIVATE cabsim_terrain GTest::gtest_main)
target_compile_definitions(terrain_tests PRIVATE CABSIM_SHARED_DATA="${CABSIM_SHARED_DATA}")
gtest_discover_tests(terrain_tests)
