add_executable(vehicle_tests test_tir_file.cpp test_magic_formula.cpp test_tyre_moments.cpp test_maneuvers.cpp test_impact.cpp
  test_driveline.cpp test_physics_world.cpp test_puncture.cpp test_wheel_layout.cpp)
target_link_libraries(vehicle_tests PRIVATE cabsim_vehicle GTest::gtest_main)
target_compile_definitions(vehicle_tests PRIVATE CABSIM_SAMPLE_DATA="${CABSIM_SAMPLE_DATA}")
# The maneuver tests run whole vehicles for tens of simulated seconds each: give them time on a
# shared 2-core CI machine.
gtest_discover_tests(vehicle_tests PROPERTIES TIMEOUT 300)

# Prints ns per force evaluation (Google Benchmark); not a test.
find_package(benchmark REQUIRED)
add_executable(bench_tyre bench_tyre.cpp)
target_link_libraries(bench_tyre PRIVATE cabsim_vehicle benchmark::benchmark)
target_compile_definitions(bench_tyre PRIVATE CABSIM_SAMPLE_DATA="${CABSIM_SAMPLE_DATA}")

# The C API from plain C (C11), linked to the shared library alone: what an outside tool sees.
add_executable(test_c_api test_c_api.c)
set_target_properties(test_c_api PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON C_EXTENSIONS OFF)
target_link_libraries(test_c_api PRIVATE cabsim_vehicle_c m)
target_compile_definitions(test_c_api PRIVATE CABSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME vehicle.c_api COMMAND test_c_api)
set_tests_properties(vehicle.c_api PROPERTIES TIMEOUT 120)

add_test(NAME cli.tyre_eval COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/tyre_eval_cli.sh $<TARGET_FILE:cabsim> ${CABSIM_SAMPLE_DATA}/tyres)
