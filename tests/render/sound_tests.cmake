# Tests of the sound (render/sound*): OpenAL Soft's loopback device renders WAV files that the
# tests read back; no sound card needed. Included from tests/render/CMakeLists.txt.
add_executable(render_sound_tests ${CMAKE_CURRENT_LIST_DIR}/test_sound.cpp)
target_link_libraries(render_sound_tests PRIVATE cabsim_sound GTest::gtest_main)
gtest_discover_tests(render_sound_tests DISCOVERY_TIMEOUT 60)

# The live device's speaker layout, played through OpenAL Soft's wave backend: a program of its
# own, because OpenAL reads its configuration once per process.
add_executable(render_sound_live_tests ${CMAKE_CURRENT_LIST_DIR}/test_sound_live.cpp)
target_link_libraries(render_sound_live_tests PRIVATE cabsim_sound GTest::gtest_main)
gtest_discover_tests(render_sound_live_tests DISCOVERY_TIMEOUT 60)

# Benchmark, not a test: prints sound_update_us per external step (goal <= 50 us).
add_executable(bench_sound ${CMAKE_CURRENT_LIST_DIR}/test_sound_bench.cpp)
target_link_libraries(bench_sound PRIVATE cabsim_sound)
