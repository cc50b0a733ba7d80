#pragma once
// Loaders for Chrono::Vehicle powertrain JSON files (the HMMWV set in shared/data/vehicles):
// engine torque maps and automatic transmissions with a torque converter.
//
// Templates read:
//   EngineSimpleMap                 "Maximal Engine Speed RPM", "Map Full Throttle",
//                                   "Map Zero Throttle"; torque = zero + throttle*(full - zero)
//   EngineShafts                    "Torque Map", "Losses Map" (+ inertias);
//                                   torque = losses + throttle*torque_map (Chrono's EngineShafts)
//   AutomaticTransmissionSimpleMap  "Gear Box": ratios, "Shift Points Map RPM" [down, up] per gear
//   AutomaticTransmissionShafts     "Gear Box": ratios, "Upshift RPM", "Downshift RPM",
//                                   "Shift Latency"; "Torque Converter": capacity factor and
//                                   torque ratio maps over the speed ratio (+ inertias)
// Units as Chrono writes them: map abscissae in rpm, torques in N m, inertias in kg m^2. Gear
// ratios are Chrono's: output (driveshaft) speed over engine speed, so 0.1708 is a 5.85:1 first
// gear and the reverse ratio is negative. The torque converter's capacity factor K is Chrono's:
// pump torque = (omega_pump / K)^2 with omega in rad/s; the torque ratio is turbine / pump torque.
//
// Files are JSON with // comments. A syntax error, a missing or unknown key, a value of the wrong
// type or out of range is an InputError with the file, the line of the offending key and the
// allowed range.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace cabsim::vehicle {

// A piecewise-linear map y(x), x strictly increasing; held constant beyond its ends.
struct Curve {
  std::vector<double> x, y;
  double operator()(double at) const;
  bool empty() const { return x.empty(); }
};

struct EngineData {
  enum class Model { simple_map, shafts };
  std::string name;
  Model model = Model::simple_map;
  double max_speed_rpm = 0.0;  // SimpleMap: the file's; Shafts: the last map point's rpm
  Curve full_throttle_nm;      // SimpleMap "Map Full Throttle"; Shafts "Torque Map"
  Curve zero_throttle_nm;      // SimpleMap "Map Zero Throttle"; Shafts "Losses Map"
  double motor_block_inertia = 0.0, motorshaft_inertia = 0.0;  // Shafts only (kg m^2)

  // Engine torque at the crankshaft for a throttle in [0, 1], by the template's rule.
  double torque_nm(double rpm, double throttle) const;
};

struct TorqueConverterData {
  Curve capacity_factor;  // K over speed ratio turbine/pump, in rad/s per sqrt(N m)
  Curve torque_ratio;     // turbine torque / pump torque over speed ratio
};

struct TransmissionData {
  enum class Model { simple_map, shafts };
  std::string name;
  Model model = Model::simple_map;
  std::vector<double> forward_ratios;  // output/input speed, increasing with the gear
  double reverse_ratio = 0.0;          // < 0
  struct Shift {
    double downshift_rpm = 0.0, upshift_rpm = 0.0;
  };
  std::vector<Shift> shift_points;  // one per forward gear
  double shift_latency_s = 0.0;     // Shafts only; 0 when the file has none
  std::optional<TorqueConverterData> torque_converter;
  double transmission_block_inertia = 0.0, input_shaft_inertia = 0.0, motorshaft_inertia = 0.0,
         driveshaft_inertia = 0.0;  // Shafts only (kg m^2)
};

EngineData load_engine_json(const std::filesystem::path& path);
EngineData parse_engine_json(const std::string& text, const std::string& file_for_messages);
TransmissionData load_transmission_json(const std::filesystem::path& path);
TransmissionData parse_transmission_json(const std::string& text, const std::string& file_for_messages);

}  // namespace cabsim::vehicle
