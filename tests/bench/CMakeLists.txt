# Benchmarks print figures; they are not tests (nothing here is run by ctest).
add_executable(bench_core bench_core.cpp)
target_link_libraries(bench_core PRIVATE cabsim_session)
