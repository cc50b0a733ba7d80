add_executable(terrain_tests test_heightmap.cpp)
target_link_libraries(terrain_tests PRIVATE cabsim_terrain GTest::gtest_main)
target_compile_definitions(terrain_tests PRIVATE CABSIM_SHARED_DATA="${CABSIM_SHARED_DATA}")
gtest_discover_tests(terrain_tests)

# ROAM, soil, deformation and importers (issue 4).
add_executable(terrain_lod_tests test_roam.cpp test_soil.cpp test_deformation.cpp)
target_link_libraries(terrain_lod_tests PRIVATE cabsim_terrain GTest::gtest_main)
target_compile_definitions(terrain_lod_tests PRIVATE CABSIM_SHARED_DATA="${CABSIM_SHARED_DATA}")
gtest_discover_tests(terrain_lod_tests DISCOVERY_TIMEOUT 60)
