#include "motion/bench_figures.hpp"

#include <cmath>

#include "motion/cueing.hpp"
#include "motion/settings.hpp"
#include "sim/core/constants.hpp"
#include "sim/core/cpu_time.hpp"
#include "sim/core/paths.hpp"

namespace cabsim::motion {

double washout_step_us() {
  const MotionSettings settings = load_motion_settings(resolve_content_path("calibration/platform.toml"),
                                                       resolve_content_path("calibration/washout.toml"));
  MotionCueing cueing(settings, 0.01);
  constexpr int kSteps = 100000;
  const double cpu0 = thread_cpu_s();
  for (int i = 0; i < kSteps; ++i) {
    const double t = i * 0.01;
    WashoutInput in;
    in.specific_force = {2.0 * std::sin(0.7 * t), 1.5 * std::sin(0.3 * t), gravity_mps2};
    in.angular_velocity = {0.05 * std::sin(1.1 * t), 0.02 * std::sin(0.5 * t), 0.1 * std::sin(0.2 * t)};
    cueing.step(t, in);
  }
  return (thread_cpu_s() - cpu0) / kSteps * 1e6;
}

}  // namespace cabsim::motion
