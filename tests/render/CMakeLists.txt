# tests of render/ and of calibration/'s screen geometry
add_executable(render_screen_tests test_screens.cpp)
target_link_libraries(render_screen_tests PRIVATE cabsim_calibration GTest::gtest_main)
gtest_discover_tests(render_screen_tests)

# Renders through EGL (Mesa's surfaceless platform without a GPU).
add_executable(render_tests test_offscreen.cpp test_video.cpp test_views.cpp test_ruts.cpp test_objects.cpp test_wheels.cpp
  test_remote_vehicles.cpp)
target_link_libraries(render_tests PRIVATE cabsim_render PkgConfig::LIBAV GTest::gtest_main)
gtest_discover_tests(render_tests DISCOVERY_TIMEOUT 60)

# The live display (render/live_display.hpp): its render thread on EGL, its windows on an Xvfb the
# tests start themselves (skipped, saying so, where Xvfb is not installed).
find_package(X11 REQUIRED)
add_executable(render_live_tests test_live_display.cpp)
target_link_libraries(render_live_tests PRIVATE cabsim_render X11::X11 GTest::gtest_main)
gtest_discover_tests(render_live_tests DISCOVERY_TIMEOUT 60)

# Benchmark, not a test: the session's real-time pacing (tick lateness) without and with the live
# display drawing, in one run.
add_executable(bench_live_display bench_live_display.cpp)
target_link_libraries(bench_live_display PRIVATE cabsim_render cabsim_session)

# Benchmark, not a test: prints render_frame_ms for the four channels.
add_executable(bench_render bench_render.cpp)
target_link_libraries(bench_render PRIVATE cabsim_render)
target_compile_definitions(bench_render PRIVATE CABSIM_SAMPLE_DATA="${CABSIM_SAMPLE_DATA}")
cabsim_run_serial(render_live_tests LiveDisplay.PublishingNeverWaitsForAHeldRenderThreadWhichThenDrawsTheNewest)
