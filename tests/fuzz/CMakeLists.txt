# libFuzzer targets for every parser (issue 22), configured on their own with clang:
#   cmake -S . -B build-fuzz -DCABSIM_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang
# Only the sources that read files and messages are compiled (a second, instrumented copy of
# the project's parsing code), each target with AddressSanitizer and UBSan; scripts/fuzz.sh runs
# them for a bounded time over the seeds in corpus/.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "CABSIM_FUZZ needs clang (libFuzzer): -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang")
endif()
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)  # the console's token digests (console_protocol.cpp)
set(sanitizers -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
add_compile_options(-O1 -g ${sanitizers} -fsanitize=fuzzer-no-link)
add_link_options(${sanitizers})

set(root ${PROJECT_SOURCE_DIR})
set(CABSIM_SAMPLE_DATA "${root}/tests/data")
add_library(cabsim_parsers STATIC
  ${root}/sim/core/error.cpp ${root}/sim/core/input_file.cpp ${root}/sim/core/output_file.cpp ${root}/sim/core/config.cpp ${root}/sim/core/paths.cpp
  ${root}/sim/core/signals.cpp ${root}/sim/core/driver_input.cpp ${root}/sim/core/clock.cpp
  ${root}/sim/terrain/import_vrml.cpp ${root}/sim/terrain/import_rdf.cpp ${root}/sim/terrain/import_crg.cpp
  ${root}/sim/terrain/static_surface.cpp ${root}/sim/terrain/heightmap.cpp ${root}/sim/terrain/terrain.cpp
  ${root}/sim/terrain/surfaces.cpp ${root}/sim/terrain/soil.cpp ${root}/sim/terrain/deformation.cpp
  ${root}/sim/vehicle/tir_file.cpp ${root}/sim/vehicle/magic_formula.cpp ${root}/sim/vehicle/vehicle_def.cpp
  ${root}/sim/session/recording.cpp ${root}/sim/session/scenario.cpp ${root}/sim/session/condition.cpp
  ${root}/sim/session/exercise_def.cpp ${root}/sim/session/exercise.cpp
  ${root}/sim/console/console_protocol.cpp
  ${root}/calibration/cab.cpp
  ${root}/cab_io/cab_protocol.cpp ${root}/cab_io/input_calibration.cpp
  ${root}/motion/link_protocol.cpp ${root}/motion/moog.cpp ${root}/motion/settings.cpp ${root}/motion/stewart.cpp
  ${root}/classroom/samples.cpp
  ${root}/dis/pdu.cpp ${root}/dis/geodesy.cpp ${root}/dis/dead_reckoning.cpp ${root}/dis/sender.cpp)
target_include_directories(cabsim_parsers PUBLIC ${root} ${BULLET_INCLUDE_DIRS})
target_compile_definitions(cabsim_parsers PUBLIC CABSIM_SOURCE_DIR="${root}")
target_link_libraries(cabsim_parsers PUBLIC tomlplusplus::tomlplusplus Eigen3::Eigen Boost::headers Boost::system
  nlohmann_json::nlohmann_json PNG::PNG ZLIB::ZLIB OpenSSL::Crypto Threads::Threads)

set(targets tir rdf crg vrml png toml recording motion_link console classroom dis)
foreach(t ${targets})
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE cabsim_parsers)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
# The cab line parsers' target lives with its room.
add_executable(fuzz_cab_protocol ${root}/tests/cab_io/fuzz_cab_protocol.cpp)
target_link_libraries(fuzz_cab_protocol PRIVATE cabsim_parsers)
target_link_options(fuzz_cab_protocol PRIVATE -fsanitize=fuzzer)

# The parsing and core rooms' unit tests under the same sanitizers (issue 22), built against the
# same instrumented parser sources; scripts/fuzz.sh runs them before fuzzing.
find_package(GTest REQUIRED)
add_executable(sanitized_parser_tests
  ${root}/tests/core/test_config.cpp ${root}/tests/core/test_input_file.cpp
  ${root}/tests/terrain/test_import_vrml.cpp ${root}/tests/terrain/test_import_rdf.cpp
  ${root}/tests/terrain/test_import_crg.cpp ${root}/tests/terrain/test_import_limits.cpp
  ${root}/tests/vehicle/test_tir_file.cpp ${root}/tests/vehicle/test_magic_formula.cpp)
target_include_directories(sanitized_parser_tests PRIVATE ${root}/tests/terrain)
target_link_libraries(sanitized_parser_tests PRIVATE cabsim_parsers GTest::gtest_main)
target_compile_definitions(sanitized_parser_tests PRIVATE CABSIM_SAMPLE_DATA="${CABSIM_SAMPLE_DATA}"
                           CABSIM_TEST_DATA="${root}/tests/core/data")
