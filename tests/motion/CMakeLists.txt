# tests of motion/
add_executable(motion_tests test_stewart.cpp test_washout.cpp test_envelope.cpp test_link.cpp test_moog.cpp test_component.cpp)
target_link_libraries(motion_tests PRIVATE cabsim_motion GTest::gtest_main)
target_compile_definitions(motion_tests PRIVATE CABSIM_SOURCE_DIR="${CABSIM_SOURCE_DIR}")
gtest_discover_tests(motion_tests TEST_PREFIX "motion.")

# Benchmark (not a test): prints JSON with washout_step_us.
add_executable(bench_motion bench_motion.cpp)
target_link_libraries(bench_motion PRIVATE cabsim_motion Boost::system)
