#include "sim/vehicle/cli.hpp"

#include <fstream>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "sim/core/error.hpp"
#include "sim/core/text_file.hpp"
#include "sim/vehicle/maneuver.hpp"
#include "sim/vehicle/tyre_eval.hpp"

namespace cabsim {

namespace {
struct ManeuverArgs {
  std::string name;
  std::string vehicle = "content/vehicles/light_utility_4x4.toml";
  std::string surface = "asphalt_dry";
  std::optional<double> speed_kmh;
  std::string abs;
  double radius_m = 50.0;
  double grade_percent = 20.0;
  std::optional<double> duration_s;
  std::string log, summary;
};

void maneuver_command(const ManeuverArgs& a) {
  vehicle::ManeuverOptions o;
  o.name = a.name;
  o.vehicle_file = a.vehicle;
  o.surface = a.surface;
  o.speed_kmh = a.speed_kmh;
  if (a.abs == "on") o.abs = true;
  else if (a.abs == "off") o.abs = false;
  else if (!a.abs.empty()) throw InputError("--abs must be on or off, not '" + a.abs + "'");
  o.radius_m = a.radius_m;
  o.grade_percent = a.grade_percent;
  o.duration_s = a.duration_s;
  const vehicle::ManeuverResult r = vehicle::run_maneuver(o);
  if (!a.log.empty()) r.trace.write_csv(a.log);
  const std::string text = r.summary.dump(2);
  if (!a.summary.empty()) {
    std::ofstream out(a.summary, std::ios::binary);
    if (!(out << text << "\n")) throw InputError(a.summary, 0, 0, "cannot write the summary file");
  }
  std::cout << text << "\n";
  if (!r.summary.value("physics_ok", true)) throw RuntimeFailure("vehicle physics diverged during the maneuver");
}
}  // namespace

void register_vehicle_commands(CLI::App& app) {
  auto a = std::make_shared<ManeuverArgs>();
  CLI::App* m = app.add_subcommand("maneuver", "Standard vehicle test on flat ground of one surface; prints a JSON summary");
  m->add_option("NAME", a->name, "brake | accelerate | circle | step-steer | slope-hold | coastdown")->required();
  m->add_option("--vehicle", a->vehicle, "Vehicle file (or the name of a shipped vehicle)")->capture_default_str();
  m->add_option("--surface", a->surface, "Surface name (cabsim list surfaces)")->capture_default_str();
  m->add_option("--speed", a->speed_kmh, "Speed, km/h (brake 100, step-steer 80, coastdown 100)")->check(CLI::Range(0.0, 250.0));
  m->add_option("--abs", a->abs, "on | off (default: the vehicle file's)");
  m->add_option("--radius", a->radius_m, "circle: radius, m")->capture_default_str();
  m->add_option("--grade", a->grade_percent, "slope-hold: grade, percent")->capture_default_str();
  m->add_option("--duration", a->duration_s, "accelerate (60 s) / slope-hold (30 s): length, s");
  m->add_option("--log", a->log, "CSV log of every signal per external step");
  m->add_option("--summary", a->summary, "Write the summary JSON to this file too");
  m->callback([a] { maneuver_command(*a); });

  CLI::App* tyre = app.add_subcommand("tyre", "A tyre file on its own");
  tyre->require_subcommand(1);
  struct EvalArgs {
    std::string tir, cases, out;
  };
  auto e = std::make_shared<EvalArgs>();
  CLI::App* ev = tyre->add_subcommand("eval", "Steady-state forces and moments of a Magic Formula .tir file for each row of a CSV");
  ev->add_option("FILE", e->tir, "The .tir file")->required();
  ev->add_option("--cases", e->cases, "CSV: fz,kappa,alpha,gamma,phit,vx[,pressure] (N, -, rad, rad, 1/m, m/s, Pa; ISO-W)")->required();
  ev->add_option("--out", e->out, "CSV written: the inputs but fz, then fx,fy,fz,mx,my,mz (N, N m)")->required();
  ev->callback([e] { write_text_file_checked(e->out, vehicle::evaluate_tyre_cases(e->tir, e->cases)); });
}

}  // namespace cabsim
