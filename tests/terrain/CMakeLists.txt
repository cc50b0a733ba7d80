add_executable(terrain_tests test_heightmap.cpp)
target_link_libraries(terrain_tests PRIVATE cabsim_terrain GTest::gtest_main)
target_compile_definitions(terrain_tests PRIVATE CABSIM_SAMPLE_DATA="${CABSIM_SAMPLE_DATA}")
gtest_discover_tests(terrain_tests)

# ROAM, soil, deformation and importers (issue 4).
add_executable(terrain_lod_tests test_roam.cpp test_soil.cpp test_deformation.cpp test_terrain_ruts.cpp)
target_link_libraries(terrain_lod_tests PRIVATE cabsim_terrain GTest::gtest_main)
target_compile_definitions(terrain_lod_tests PRIVATE CABSIM_SAMPLE_DATA="${CABSIM_SAMPLE_DATA}")
gtest_discover_tests(terrain_lod_tests DISCOVERY_TIMEOUT 60)

# Real terrain formats (issue 4): VRML, Adams RDF, OpenCRG, `cabsim road`.
find_package(ZLIB REQUIRED)
add_executable(terrain_import_tests test_import_vrml.cpp test_import_rdf.cpp test_import_crg.cpp test_road_tool.cpp
  test_import_limits.cpp)
target_link_libraries(terrain_import_tests PRIVATE cabsim_terrain ZLIB::ZLIB GTest::gtest_main)
target_compile_definitions(terrain_import_tests PRIVATE CABSIM_SAMPLE_DATA="${CABSIM_SAMPLE_DATA}"
                           CABSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(terrain_import_tests DISCOVERY_TIMEOUT 60)
add_test(NAME cli.road_converter COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/road_cli.sh $<TARGET_FILE:cabsim>)

# Prints the rut layer's cost per 8-wheel tick and its memory after 10 km in mud (JSON); not a test.
add_executable(bench_deformation bench_deformation.cpp)
target_link_libraries(bench_deformation PRIVATE cabsim_terrain)
