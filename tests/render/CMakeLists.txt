# tests of render/ and of calibration/'s screen geometry
add_executable(render_screen_tests test_screens.cpp)
target_link_libraries(render_screen_tests PRIVATE cabsim_calibration GTest::gtest_main)
gtest_discover_tests(render_screen_tests)

# Renders through EGL (Mesa's surfaceless platform without a GPU).
add_executable(render_tests test_offscreen.cpp test_video.cpp test_views.cpp test_ruts.cpp test_objects.cpp)
target_link_libraries(render_tests PRIVATE cabsim_render PkgConfig::LIBAV GTest::gtest_main)
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60)

# Benchmark, not a test: prints render_frame_ms for the four channels.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE cabsim_render)
target_compile_definitions(bench_render PRIVATE CABSIM_SHARED_DATA="${CABSIM_SHARED_DATA}")
include(${CMAKE_CURRENT_SOURCE_DIR}/sound_tests.cmake)
