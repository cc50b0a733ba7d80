# Tests of sound/: OpenAL Soft's loopback device renders WAV files that the tests read back; no
# sound card needed.
set(sound_test_data CABSIM_SOUNDS_DIR="${PROJECT_SOURCE_DIR}/content/sounds"
                    CABSIM_SOUND_SETTINGS="${PROJECT_SOURCE_DIR}/calibration/sound.toml")
add_executable(sound_tests test_sound.cpp test_sound_peers.cpp)
target_link_libraries(sound_tests PRIVATE cabsim_sound GTest::gtest_main)
target_compile_definitions(sound_tests PRIVATE ${sound_test_data})
gtest_discover_tests(sound_tests DISCOVERY_TIMEOUT 60)

# The live device's speaker layout, played through OpenAL Soft's wave backend: a program of its
# own, because OpenAL reads its configuration once per process.
add_executable(sound_live_tests test_sound_live.cpp)
target_link_libraries(sound_live_tests PRIVATE cabsim_sound GTest::gtest_main)
target_compile_definitions(sound_live_tests PRIVATE ${sound_test_data})
gtest_discover_tests(sound_live_tests DISCOVERY_TIMEOUT 60)
cabsim_run_serial(sound_live_tests SoundLive.QuadLayoutFromTheSettingsReachesTheLiveDevice)

# Benchmark, not a test: prints sound_update_us per external step (goal <= 50 us).
add_executable(bench_sound test_sound_bench.cpp)
target_link_libraries(bench_sound PRIVATE cabsim_sound)
target_compile_definitions(bench_sound PRIVATE ${sound_test_data})
