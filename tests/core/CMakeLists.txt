add_executable(core_tests test_game_manager.cpp test_clock.cpp test_signals.cpp test_config.cpp test_mailbox.cpp test_text_file.cpp
  test_input_file.cpp test_paths.cpp test_pacer.cpp)
target_link_libraries(core_tests PRIVATE cabsim_core GTest::gtest_main)
target_compile_definitions(core_tests PRIVATE CABSIM_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
                                              CABSIM_SOURCE_TREE="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(core_tests)
