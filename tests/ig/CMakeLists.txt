# tests of ig/: a host cab and four image generators (one per screen) offscreen on loopback DDS,
# each IG's frames compared with the host's own frames of the same simulation time.
add_test(NAME cli.ig_frames COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ig_frames.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.ig_frames PROPERTIES TIMEOUT 240 RUN_SERIAL TRUE)
# The IG's window on Xvfb (skipped without xvfb-run).
add_test(NAME cli.ig_window COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ig_window.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.ig_window PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
