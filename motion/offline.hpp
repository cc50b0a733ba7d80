#pragma once
// `cabsim washout`: the filters run offline on a recorded input or a synthetic profile, the
// same MotionCueing as a session, written as CSV and plotted.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "motion/cueing.hpp"

namespace cabsim::motion {

struct InputSample {
  double t = 0;
  WashoutInput in;
};

// Reads CONTRACT's `t,fx,fy,fz,p,q,r` CSV (columns in any order, extra columns ignored), or a
// session log with `driver/fx…` (else `vehicle/fx…`) and `vehicle/p…` columns. Throws InputError
// with the line for anything malformed, non-finite or out of time order.
std::vector<InputSample> read_input_csv(const std::filesystem::path& path);

// Synthetic profiles: "step" (surge 2 m/s²), "ramp" (surge 0 → 3 m/s² in 5 s), "sweep" (sway
// 1 m/s², 0.1 → 5 Hz), "braking" (15 m/s, 6 m/s² brake to a stop).
std::vector<InputSample> synthetic_profile(const std::string& name, double duration_s, double dt);
const std::vector<std::string>& profile_names();

struct OfflineRun {
  std::vector<InputSample> input;     // as applied at each step
  std::vector<MotionFrame> frames;
  std::optional<MpcStats> mpc;        // with [cueing] algorithm = "mpc"
};

// Engages the platform (not recorded), then applies the samples step by step (each held until
// the next one).
OfflineRun run_offline(const MotionSettings& settings, const std::vector<InputSample>& samples, double dt);

void write_output_csv(const std::filesystem::path& path, const OfflineRun& run);
// The plot as an SVG document or a PNG picture (the same layout); write_plot() picks by the
// file's extension (.svg, .png; InputError for any other).
// With `perceived` (from motion/perceived.hpp), two panels more: the perceived specific force and
// angular velocity, vehicle and platform side by side.
struct PerceivedComparison;
void write_plot_svg(const std::filesystem::path& path, const OfflineRun& run, const MotionSettings& settings,
                    const PerceivedComparison* perceived = nullptr);
void write_plot_png(const std::filesystem::path& path, const OfflineRun& run, const MotionSettings& settings,
                    const PerceivedComparison* perceived = nullptr);
void write_plot(const std::filesystem::path& path, const OfflineRun& run, const MotionSettings& settings,
                const PerceivedComparison* perceived = nullptr);
enum class PlotFormat { svg, png };
PlotFormat plot_format(const std::filesystem::path& path);

}  // namespace cabsim::motion
