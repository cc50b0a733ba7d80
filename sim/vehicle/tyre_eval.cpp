#include "sim/vehicle/tyre_eval.hpp"

#include <array>
#include <cstdio>
#include <map>
#include <numbers>

#include "sim/core/csv_table.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"
#include "sim/vehicle/magic_formula.hpp"

namespace cabsim::vehicle {

namespace {

struct Column {
  const char* name;
  double lo, hi;
  bool required;
};
// The allowed ranges: wide enough for any test rig's sweep, narrow enough to refuse a unit slip
// (degrees for radians, kN for N).
constexpr double kHalfPi = std::numbers::pi / 2.0;
const std::array<Column, 7> kColumns = {{{"fz", 0.0, 1e6, true},
                                         {"kappa", -10.0, 10.0, true},
                                         {"alpha", -kHalfPi, kHalfPi, true},
                                         {"gamma", -kHalfPi, kHalfPi, true},
                                         {"phit", -100.0, 100.0, true},
                                         {"vx", -100.0, 100.0, true},
                                         {"pressure", 0.0, 1e7, false}}};

std::map<std::string, std::size_t> columns_of(const CsvTable& t) {
  std::map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < t.header().size(); ++i) {
    const std::string& h = t.header()[i];
    bool known = false;
    for (const Column& c : kColumns) known = known || h == c.name;
    if (!known) t.fail_header("unknown column " + quoted_text(h) + "; allowed: fz, kappa, alpha, gamma, phit, vx, pressure");
    if (!at.emplace(h, i).second) t.fail_header("column " + quoted_text(h) + " appears twice");
  }
  for (const Column& c : kColumns)
    if (c.required && !at.count(c.name)) t.fail_header(std::string("the header has no ") + c.name + " column");
  return at;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

}  // namespace

std::string evaluate_tyre_cases(const std::filesystem::path& tir_file, const std::filesystem::path& cases) {
  const MagicFormulaTyre tyre = MagicFormulaTyre::from_file(tir_file);
  const CsvTable table = CsvTable::read(cases, 64 * kMiB, "tyre cases");
  const std::map<std::string, std::size_t> at = columns_of(table);
  const bool with_pressure = at.count("pressure") != 0;

  std::string out = "kappa,alpha,gamma,phit,vx";
  if (with_pressure) out += ",pressure";
  out += ",fx,fy,fz,mx,my,mz\n";
  for (const CsvTable::Row& row : table.rows()) {
    std::map<std::string, double> v;
    for (const Column& c : kColumns)
      if (at.count(c.name)) v[c.name] = table.number(row, at.at(c.name), c.name, c.lo, c.hi);
    // Turn slip is not in the model yet: a case that asks for it is refused, not answered as if
    // the path were straight.
    if (v["phit"] != 0.0)
      table.fail(row, at.at("phit"), "turn slip is not modelled yet (cabsim evaluates phit = 0 only)");
    TyreInput in;
    in.fz_n = v["fz"];
    in.slip_ratio = v["kappa"];
    in.slip_angle_rad = v["alpha"];
    in.camber_rad = v["gamma"];
    in.vx_mps = v["vx"];
    in.pressure_pa = with_pressure ? v["pressure"] : 0.0;
    const TyreOutput f = tyre.forces(in);
    out += number(in.slip_ratio) + "," + number(in.slip_angle_rad) + "," + number(in.camber_rad) + "," + number(v["phit"]) + "," +
           number(in.vx_mps);
    if (with_pressure) out += "," + number(in.pressure_pa);
    for (double x : {f.fx_n, f.fy_n, in.fz_n, f.mx_nm, f.my_nm, f.mz_nm}) out += "," + number(x);
    out += "\n";
  }
  return out;
}

}  // namespace cabsim::vehicle
