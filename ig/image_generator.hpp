#pragma once
// The image generator (`cabsim ig`): one or more of a cab's screens drawn on another machine
// from what the cab publishes in the classroom (classroom/classroom.idl):
//   - the cab's scenario (its session record's `scenario`) gives the terrain, its colours and the
//     scenario's objects' shapes;
//   - the cab's entity states give its pose, its wheels (steer, travel; the spin integrated over
//     the samples' times as the cab's own render integrates it), the weather and time of day, and
//     where its physics has the scenario's objects (the first 256);
//   - the other cabs' entity states, dead-reckoned to now (classroom/dead_reckoning.hpp) as a
//     cab's peer table does, drawn by their kinds' models; stale after 1 s, gone after 5 s.
// Frame-synchronous: with --frames every Nth sample of the cab (sample_number + 1 a multiple of
// N: the cab's external step (k+1) N, where its own --frames writes frame k) is drawn at exactly
// that sample's simulation time and written as DIR/frame_tSSSSS.SSSS_<screen>.png, so several
// IGs write the same instants. The live display (--display) draws the newest sample's time,
// interpolated between the two newest samples as the cab's live display does (render time =
// newest time - one sample period + the wall time since it arrived, at most one period).
// Reads the classroom; publishes nothing.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cabsim::ig {

struct IgOptions {
  std::string classroom;
  std::uint32_t domain = 0;
  std::string cab_id;
  std::vector<std::string> screens;  // names in calibration/cab.toml, drawn in that file's order
  std::string display = "none";      // none | offscreen | window | windows (as `run --display`)
  double display_fps = 60.0;
  std::vector<int> display_size = {480, 270};
  std::filesystem::path frames;  // "" none
  int frame_every = 1;
  int frame_width = 640, frame_height = 360;  // as `run --frames` draws
  std::optional<double> duration_s;  // wall seconds of drawing; default until the cab's session ends
  double wait_s = 30.0;              // for the cab's session record and first sample
  // One line per frame written or shown: wall clock, simulation time drawn, the sender's clock of
  // the newest sample it drew from (the benchmark's age and skew; tests/ig/ig_bench.py).
  std::filesystem::path frame_log;
  bool quiet = false;
};

// Runs until the duration passes or the cab's session ends (its record says `ended`, or it has
// sent nothing for 5 s after it was seen). Throws InputError (unknown screen, no such cab within
// wait_s, a scenario this installation lacks), RuntimeFailure (no GL, no DDS).
// Returns how many frames it wrote or showed.
std::int64_t run_image_generator(const IgOptions& options);

}  // namespace cabsim::ig
