# tests of sim/console/: the server over a bare signal table (GoogleTest), and a real-browser test
# of the page against a real session (headless Debian chromium driven by npm's playwright-core).
# test_console_tls.cpp makes a throwaway certificate with the openssl command (package openssl)
# and speaks TLS to the server with Beast over OpenSSL.
find_package(OpenSSL REQUIRED)
add_executable(console_tests test_console_server.cpp test_console_map.cpp test_console_review.cpp test_console_tls.cpp)
target_link_libraries(console_tests PRIVATE cabsim_console GTest::gtest_main OpenSSL::SSL OpenSSL::Crypto)
target_compile_definitions(console_tests PRIVATE CABSIM_CONSOLE_CONTENT="${PROJECT_SOURCE_DIR}/content/console"
                                                 CABSIM_SOURCE_TREE="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(console_tests DISCOVERY_TIMEOUT 30)
cabsim_run_serial(console_tests ConsoleServerTest.StateAndSignalsAreJson ConsoleServerTest.WebSocketStreamsTelemetryAtTwentyHertz
                  ConsoleServerTest.SetChangesAWritableSignalAndPauseStopsTime
                  ConsoleServerTest.SixteenClientsAtTwentyHertzNeverSlowTheSimulation
                  ConsoleServerBigTableTest.AStalledClientNeverSlowsTheSimulationOrOthers
                  ConsoleServerTest.ABurstOfCommandsIsAnsweredNotDisconnected
                  ConsoleServerTest.WrongTokensAreRateLimitedPerAddress
                  ConsoleServerTest.IdleConnectionsAreCappedAndTimedOut
                  ConsoleServerTest.OutOfDescriptorsTheServerBacksOffInsteadOfSpinning
                  ConsoleTlsTest.AClientThatNeverHandshakesIsClosed)

# The console's options in a real-time `cabsim run` (token file and environment, HTTPS checked
# with openssl s_client, bad TLS files): serial, it runs sessions in real time.
add_test(NAME cli.console_options COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_console.sh $<TARGET_FILE:cabsim>)
set_tests_properties(cli.console_options PROPERTIES TIMEOUT 120 RUN_SERIAL TRUE)

# A real session (default scenario, paced in real time) with the console on an ephemeral port:
# the browser test's server. It prints one line "CONSOLE_URL http://127.0.0.1:PORT/?token=T".
add_executable(console_session_server console_session_server.cpp)
target_link_libraries(console_session_server PRIVATE cabsim_console cabsim_session)
if(TARGET cabsim_motion)  # the motion room may be left out (CABSIM_SKIP_ROOMS): then no platform
  target_link_libraries(console_session_server PRIVATE cabsim_motion)
  target_compile_definitions(console_session_server PRIVATE CABSIM_TEST_MOTION=1)
endif()

find_program(CABSIM_NODE node)
if(CABSIM_NODE)
  add_test(NAME console_browser
           COMMAND ${CMAKE_COMMAND} -E env CABSIM_CONSOLE_SERVER=$<TARGET_FILE:console_session_server>
                   ${CABSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  # 77: chromium or node_modules/playwright-core missing; the test says which.
  # RUN_SERIAL: it checks the telemetry rate and a paused clock in real time.
  set_tests_properties(console_browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
  # The same over HTTPS and WSS (a certificate made by openssl req), with the network's guards.
  add_test(NAME console_browser_https
           COMMAND ${CMAKE_COMMAND} -E env CABSIM_CONSOLE_SERVER=$<TARGET_FILE:console_session_server> CABSIM_CONSOLE_TLS=1
                   ${CABSIM_NODE} ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.mjs
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
  set_tests_properties(console_browser_https PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120 RUN_SERIAL TRUE)
endif()
