#pragma once
// CPU time of the calling thread: the benchmarks compare costs under whatever else the machine
// runs (a shared 2-core machine halves wall-clock figures at random); wall time goes beside it.
#include <ctime>

namespace cabsim {

inline double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

}  // namespace cabsim
