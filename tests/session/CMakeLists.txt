add_executable(session_tests test_session.cpp test_soil_wheels.cpp test_scenario_errors.cpp test_scripted_inputs.cpp test_recording.cpp test_exercise.cpp test_training.cpp
  test_road_surface.cpp test_log_signals.cpp)
target_link_libraries(session_tests PRIVATE cabsim_session GTest::gtest_main)
target_compile_definitions(session_tests PRIVATE CABSIM_SAMPLE_DATA="${CABSIM_SAMPLE_DATA}")
gtest_discover_tests(session_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)

# The command as a user runs it: exit codes, one error line, SIGKILL then replay.
add_test(NAME cli.errors_exit_2_with_one_line COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_errors.sh $<TARGET_FILE:cabsim>)
if(TARGET cabsim_render)  # the live display's options are checked where the build has them
  set_tests_properties(cli.errors_exit_2_with_one_line PROPERTIES ENVIRONMENT CABSIM_WITH_RENDER=1)
endif()
add_test(NAME cli.killed_session_replays COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_replay.sh $<TARGET_FILE:cabsim>)
add_test(NAME cli.run_defaults_and_list COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_defaults.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.killed_session_replays cli.run_defaults_and_list PROPERTIES TIMEOUT 120)
# RUN_SERIAL (with the cab and reload scripts below): fixed sleeps against a real-time session.
set_tests_properties(cli.killed_session_replays PROPERTIES RUN_SERIAL TRUE)
target_compile_definitions(session_tests PRIVATE CABSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(TARGET cabsim_motion AND TARGET cabsim_render)  # stewart and washout; screens
  add_test(NAME cli.engineer_tools COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_tools.sh $<TARGET_FILE:cabsim>)
  set_tests_properties(cli.engineer_tools PROPERTIES TIMEOUT 120)
endif()
if(TARGET cabsim_cab_io)
  add_test(NAME cli.cab_session_replays COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cab_session_replay.sh $<TARGET_FILE:cabsim>
           ${PROJECT_SOURCE_DIR}/tests/cab_io/data/short_drive.csv)
  set_tests_properties(cli.cab_session_replays PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
endif()
add_test(NAME cli.log_signals COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_log_signals.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.log_signals PROPERTIES TIMEOUT 120)
add_test(NAME cli.trainee COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_trainee.sh $<TARGET_FILE:cabsim>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.trainee PROPERTIES TIMEOUT 120)
add_test(NAME cli.exercise_and_report COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_exercise.sh $<TARGET_FILE:cabsim>
         WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.exercise_and_report PROPERTIES TIMEOUT 120)
if(TARGET cabsim_motion)
  add_test(NAME cli.reload_then_replay COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/reload_replay.sh $<TARGET_FILE:cabsim> ${PROJECT_SOURCE_DIR})
  set_tests_properties(cli.reload_then_replay PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
endif()
# Every shipped scenario and exercise logs what it logged before the redesign (tests/data/golden),
# and replays to the same log. Regenerate with `golden_logs.sh build/cabsim . --update` only for a
# named change of behaviour, and say which logs changed and why in the commit. The logs hold the
# signals of every room, so a build that leaves rooms out has no golden logs.
if(NOT CABSIM_SKIP_ROOMS)
  add_test(NAME session.golden_logs COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/golden_logs.sh $<TARGET_FILE:cabsim> ${PROJECT_SOURCE_DIR})
  set_tests_properties(session.golden_logs PROPERTIES TIMEOUT 900)
endif()
# Hostile input through the command line (issue 22): devices, FIFOs, long spans, wrong JSON types.
add_test(NAME cli.hostile_input COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/hostile_input.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.hostile_input PROPERTIES TIMEOUT 300)
# A diverging vehicle stops run and replay (exit 1, one line), the platform e-stopped to park over
# its link: real time against platform-sim's fixed listening window, so alone.
add_test(NAME cli.divergence_stops_the_session COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/divergence.sh $<TARGET_FILE:cabsim> ${PROJECT_SOURCE_DIR})
set_tests_properties(cli.divergence_stops_the_session PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)
cabsim_run_serial(session_tests Session.RealTimePacingNeverRunsAheadOfTheClock Session.LiveSourcePacesTickByTick
                  Session.PacingCountsEveryStepAcrossAPause Session.StopSaysWhoStoppedIt)
add_test(NAME cli.full_disk_is_an_error COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/full_disk.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.full_disk_is_an_error PROPERTIES TIMEOUT 180 SKIP_RETURN_CODE 77)
