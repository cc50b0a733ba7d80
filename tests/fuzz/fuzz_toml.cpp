// The TOML settings files: the first byte picks the loader (scenario, exercise, vehicle, terrain,
// cab, cab inputs calibration, platform, washout), the rest is the file's text.
#include "calibration/cab.hpp"
#include "cab_io/input_calibration.hpp"
#include "fuzz_support.hpp"
#include "motion/settings.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/scenario.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/vehicle/vehicle_def.hpp"

using namespace cabsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const std::string text(fuzz::text_of(data + 1, size - 1));
  fuzz::refusal_allowed([&] {
    const TomlDocument doc = parse_toml_text(text, "/nonexistent/fuzz.toml");
    switch (data[0] % 8) {
      case 0: (void)session::load_scenario_def(doc); break;
      case 1: (void)session::load_exercise_def(doc); break;
      case 2: (void)vehicle::load_vehicle_def(doc); break;
      case 3: (void)terrain::load_terrain_def(doc); break;
      case 4: (void)calibration::parse_cab(doc); break;
      case 5: (void)cab::read_cab_input_calibration(doc); break;
      case 6: (void)motion::read_platform_geometry(doc); break;
      default: (void)motion::read_washout_params(doc); break;
    }
  });
  return 0;
}
