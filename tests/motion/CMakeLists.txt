# tests of motion/
add_executable(motion_tests test_stewart.cpp test_washout.cpp test_envelope.cpp test_link.cpp test_moog.cpp test_component.cpp
  test_plot_png.cpp test_vestibular.cpp)
target_link_libraries(motion_tests PRIVATE cabsim_motion PNG::PNG GTest::gtest_main)
target_compile_definitions(motion_tests PRIVATE CABSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(motion_tests TEST_PREFIX "motion.")

# The MPC cueing's QP solver against Ipopt (coinor-libipopt-dev, scripts/setup.sh).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
add_executable(motion_mpc_tests test_mpc.cpp)
target_link_libraries(motion_mpc_tests PRIVATE cabsim_motion PkgConfig::IPOPT GTest::gtest_main)
gtest_discover_tests(motion_mpc_tests TEST_PREFIX "motion.")

# Benchmark (not a test): prints JSON with washout_step_us.
add_executable(bench_motion bench_motion.cpp)
target_link_libraries(bench_motion PRIVATE cabsim_motion Boost::system)

# Tests that drive motion/ inside a real session (cross the rooms: tests may).
if(TARGET cabsim_session)
  add_executable(motion_session_tests test_outsim.cpp test_platform_divergence.cpp)
  target_link_libraries(motion_session_tests PRIVATE cabsim_motion cabsim_session GTest::gtest_main)
  target_compile_definitions(motion_session_tests PRIVATE CABSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(motion_session_tests TEST_PREFIX "motion." DISCOVERY_TIMEOUT 60)
  # Counts the frames of the paced ramp to park on a live link: alone, so none is coalesced.
  cabsim_run_serial(motion_session_tests motion.PlatformDivergence.ADivergingVehicleLeavesThePlatformEStoppedAtPark)
endif()

# Benchmark (not a test): the end-to-end latency through the real `cabsim run` (cab line in over
# UDP to the first motion datagram carrying its effect). Prints JSON in ms.
if(TARGET cabsim_cab_io AND TARGET cabsim)
  add_executable(bench_end_to_end bench_end_to_end.cpp)
  target_link_libraries(bench_end_to_end PRIVATE cabsim_motion cabsim_cab_io Boost::system)
  target_compile_definitions(bench_end_to_end PRIVATE CABSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             CABSIM_BINARY="$<TARGET_FILE:cabsim>")
endif()
