# tests of cab_io/: protocol, calibration, safe state, links on loopback UDP and pseudo-terminals,
# the output component, and the whole chain through a lost link.
add_executable(cab_io_tests
  test_protocol.cpp test_calibration.cpp test_safe_state.cpp test_link.cpp test_output.cpp test_tools.cpp)
# The output's engine-lamp tests drive a real vehicle (sim/vehicle) into the component.
target_link_libraries(cab_io_tests PRIVATE cabsim_cab_io cabsim_vehicle Boost::system util GTest::gtest_main)
target_compile_definitions(cab_io_tests PRIVATE
  CABSIM_CALIBRATION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../calibration"
  CABSIM_CAB_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
gtest_discover_tests(cab_io_tests)

# Figures (benchmarks, not tests): parser throughput, and link latency as JSON.
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(cab_io_bench bench_cab_io.cpp)
  target_link_libraries(cab_io_bench PRIVATE cabsim_cab_io benchmark::benchmark)
endif()
add_executable(cab_io_latency latency_cab_io.cpp)
target_link_libraries(cab_io_latency PRIVATE cabsim_cab_io util)

# libFuzzer target, built with Debian's clang when it is installed (the project compiler may be
# GCC, which has no libFuzzer); the test runs it for a bounded time with a memory limit.
find_program(CABSIM_CLANGXX NAMES clang++ clang++-14)
if(CABSIM_CLANGXX AND NOT DEFINED CABSIM_CLANG_HAS_LIBFUZZER)
  # Checked once: clang without its libFuzzer runtime must not break the build.
  file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.cpp
       "#include <cstddef>\n#include <cstdint>\nextern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }\n")
  execute_process(COMMAND ${CABSIM_CLANGXX} -fsanitize=fuzzer ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe.cpp
                          -o ${CMAKE_CURRENT_BINARY_DIR}/fuzz_probe
                  RESULT_VARIABLE probe_rc OUTPUT_QUIET ERROR_QUIET)
  if(probe_rc EQUAL 0)
    set(CABSIM_CLANG_HAS_LIBFUZZER ON CACHE BOOL "clang can build libFuzzer targets")
  else()
    set(CABSIM_CLANG_HAS_LIBFUZZER OFF CACHE BOOL "clang can build libFuzzer targets")
  endif()
endif()
if(CABSIM_CLANGXX AND CABSIM_CLANG_HAS_LIBFUZZER)
  set(fuzz_bin ${CMAKE_CURRENT_BINARY_DIR}/fuzz_cab_protocol)
  add_custom_command(OUTPUT ${fuzz_bin}
    COMMAND ${CABSIM_CLANGXX} -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -I${PROJECT_SOURCE_DIR}
            ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_cab_protocol.cpp ${PROJECT_SOURCE_DIR}/cab_io/cab_protocol.cpp -o ${fuzz_bin}
    DEPENDS fuzz_cab_protocol.cpp ${PROJECT_SOURCE_DIR}/cab_io/cab_protocol.cpp ${PROJECT_SOURCE_DIR}/cab_io/cab_protocol.hpp
    COMMENT "libFuzzer target for the cab line parsers (clang)")
  add_custom_target(cab_io_fuzz ALL DEPENDS ${fuzz_bin})
  # New inputs go to the build tree's corpus; the seeds in the source tree are only read.
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus)
  add_test(NAME cab_io_fuzz_parsers
    COMMAND ${fuzz_bin} -max_total_time=20 -rss_limit_mb=512 -timeout=5 -max_len=4096
            ${CMAKE_CURRENT_BINARY_DIR}/fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_corpus)
endif()

# The desk's controllers and keyboard: the mapping without a device, and the SDL link end to end
# with SDL's virtual joystick (no hardware) and SDL's display-less video driver for the keyboard window.
find_package(SDL2 REQUIRED CONFIG)
add_executable(cab_io_controller_tests test_controller_mapping.cpp test_controller_sdl.cpp)
target_link_libraries(cab_io_controller_tests PRIVATE cabsim_cab_io SDL2::SDL2 GTest::gtest_main)
target_compile_definitions(cab_io_controller_tests PRIVATE
  CABSIM_CALIBRATION_DIR="${CMAKE_CURRENT_SOURCE_DIR}/../../calibration")
gtest_discover_tests(cab_io_controller_tests PROPERTIES ENVIRONMENT "SDL_VIDEODRIVER=dummy;SDL_AUDIODRIVER=dummy")
cabsim_run_serial(cab_io_tests CabLink.UdpLinesArriveCountAndTimeOut CabEndToEnd.LostLinkEntersAndLeavesTheSafeState
                  CabCommands.CalibrateInputsJoinsAnExistingCalibrateAndPrintsLiveValues)
