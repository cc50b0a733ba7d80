find_package(GTest REQUIRED)
include(GoogleTest)
# Each room's tests in their own folder; the real data files they read are in tests/data (SOURCES.md).
set(CABSIM_SAMPLE_DATA "${PROJECT_SOURCE_DIR}/tests/data")

# Tests whose verdict depends on the wall clock (elapsed-time bounds, rates, p99 thresholds, fixed
# sleeps) run alone, never beside the rest of a parallel ctest. Plain add_test tests get
# RUN_SERIAL directly; for GoogleTest programs, cabsim_run_serial(TARGET NAME...) after the
# target's gtest_discover_tests: the discovered names exist only when CTest runs, so the property
# is set by a file CTest includes after the discovered list (<TARGET>_TESTS), and a name missing
# from that list becomes a failing test that says so, rather than a test silently run in parallel.
function(cabsim_run_serial target)
  set(file ${CMAKE_CURRENT_BINARY_DIR}/${target}_run_serial.cmake)
  list(JOIN ARGN " " names)
  file(WRITE ${file} "if(DEFINED ${target}_TESTS)
  foreach(name ${names})
    list(FIND ${target}_TESTS \${name} at)
    if(at EQUAL -1)
      add_test(\${name}.run_serial_lost /bin/sh -c \"echo 'no test \${name} in ${target}: update cabsim_run_serial in ${CMAKE_CURRENT_LIST_FILE}'; exit 1\")
    else()
      set_tests_properties(\${name} PROPERTIES RUN_SERIAL TRUE)
    endif()
  endforeach()
endif()
")
  set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${file})
endfunction()
add_subdirectory(core)
add_subdirectory(terrain)
add_subdirectory(vehicle)
add_subdirectory(session)
# The tests of a room left out of the build (CABSIM_SKIP_ROOMS) are left out with it.
foreach(room IN LISTS CABSIM_OPTIONAL_ROOMS)
  if(TARGET cabsim_${room} AND IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${room})
    add_subdirectory(${room})
  endif()
endforeach()
if(TARGET cabsim_ig)
  add_subdirectory(ig)
endif()
add_subdirectory(bench)
