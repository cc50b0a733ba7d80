#include "sim/terrain/soil.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim::terrain {

namespace {

// Line and column (1-based) of a byte offset.
std::pair<int, int> position_of(const std::string& text, std::size_t offset) {
  int line = 1, col = 1;
  for (std::size_t i = 0; i < offset && i < text.size(); ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return {line, col};
}

// The line where "key" first appears, for messages about its value.
int line_of_key(const std::string& text, const std::string& key) {
  const std::size_t at = text.find('"' + key + '"');
  return at == std::string::npos ? 0 : position_of(text, at).first;
}

}  // namespace

std::vector<std::optional<SoilParams>> soil_by_surface(const SurfaceTable& surfaces) {
  std::vector<std::optional<SoilParams>> out;
  for (const auto& surface : surfaces.all()) {
    if (!surface.deformable || !surface.soil) {
      out.emplace_back();
      continue;
    }
    SoilParams p;
    p.k_c = surface.soil->k_c_n_per_m_n1;
    p.k_phi = surface.soil->k_phi_n_per_m_n2;
    p.n = surface.soil->n_exponent;
    p.cohesion_pa = surface.soil->cohesion_pa;
    p.friction_rad = surface.soil->friction_angle_deg * M_PI / 180.0;
    p.janosi_k_m = surface.soil->janosi_shear_m;
    out.push_back(p);
  }
  return out;
}

SoilParams load_scm_soil(const std::filesystem::path& file) {
  const std::string text = read_input_file(file, 16 * kMiB, "soil file");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const nlohmann::json::parse_error& e) {
    const auto [line, col] = position_of(text, e.byte > 0 ? e.byte - 1 : 0);
    std::string what = e.what();
    if (const auto p = what.find("syntax error"); p != std::string::npos) what = what.substr(p);
    throw InputError(file.string(), line, col, "not valid JSON: " + printable(what, 200));
  }
  const std::string section = "Soil parameters";
  if (!j.is_object() || !j.contains(section) || !j[section].is_object())
    throw InputError(file.string(), 1, 1, "no \"" + section + "\" object (a Chrono SCM terrain file has one)");
  const nlohmann::json& s = j[section];
  const auto number = [&](const std::string& key, double lo, double hi, bool lo_open) {
    const int line = line_of_key(text, key);
    if (!s.contains(key)) throw InputError(file.string(), line_of_key(text, section), 0, "\"" + section + "\" lacks \"" + key + "\"");
    if (!s[key].is_number()) throw InputError(file.string(), line, 0, "\"" + key + "\" must be a number");
    const double v = s[key].get<double>();
    if (!std::isfinite(v) || (lo_open ? v <= lo : v < lo) || v > hi) {
      std::ostringstream m;
      m << "\"" << key << "\" = " << v << " is out of range; allowed " << (lo_open ? "(" : "[") << lo << ", " << hi << "]";
      throw InputError(file.string(), line, 0, m.str());
    }
    return v;
  };
  SoilParams p;
  p.k_phi = number("Bekker Kphi", 0.0, 1e10, false);
  p.k_c = number("Bekker Kc", 0.0, 1e9, false);
  p.n = number("Bekker n exponent", 0.0, 2.5, true);
  p.cohesion_pa = number("Mohr cohesive limit", 0.0, 1e7, false);
  p.friction_rad = number("Mohr friction limit", 0.0, 60.0, false) * M_PI / 180.0;  // the file gives degrees
  p.janosi_k_m = number("Janosi shear coefficient", 0.0, 1.0, true);
  p.elastic_pa_per_m = number("Elastic stiffness", 0.0, 1e12, true);
  p.damping_pa_s_per_m = number("Damping", 0.0, 1e10, false);
  if (p.k_phi == 0.0 && p.k_c == 0.0)
    throw InputError(file.string(), line_of_key(text, "Bekker Kphi"), 0, "\"Bekker Kphi\" and \"Bekker Kc\" are both 0: the soil would bear no load");
  return p;
}

double bekker_static_sinkage(const SoilParams& soil, double radius_m, double width_m, double load_n) {
  const double n = soil.n, d = 2.0 * radius_m;
  return std::pow(3.0 * load_n / ((3.0 - n) * (soil.k_c + width_m * soil.k_phi) * std::sqrt(d)), 2.0 / (2.0 * n + 1.0));
}

SoilContact wheel_on_soil(const SoilParams& soil, const SoilState& state, const WheelOnSoil& w) {
  if (!(w.radius_m > 0.0) || !(w.width_m > 0.0) || !(w.load_n >= 0.0) || !std::isfinite(w.load_n) ||
      !std::isfinite(w.slip) || !(w.tyre_patch_m >= 0.0))
    throw std::invalid_argument("wheel_on_soil: radius and width must be > 0, load >= 0, slip finite");
  SoilContact c;
  const double k = soil.k_c / w.width_m + soil.k_phi;  // Pa / m^n
  const double n = soil.n;
  const double z_prev = std::max(state.compacted_depth_m, 0.0);
  // Where the wheel would go on undisturbed soil. Soil already pressed deeper than that carries the
  // load elastically (Wong's repeated loading: the rut's soil was pressed to this pressure before),
  // so a second equal pass only deepens the rut where the first one did not reach.
  const double z_virgin = w.load_n > 0.0 ? bekker_static_sinkage(soil, w.radius_m, w.width_m, w.load_n) : 0.0;
  const double depth = std::max(z_virgin, z_prev);
  c.pressure_pa = k * std::pow(depth, n);
  // Bekker's sinkage is the depth under load; once the wheel has passed the rut springs back by
  // p / k_e, and the next wheel first presses that elastic part down again.
  const double rebound = std::min(k * std::pow(z_virgin, n) / soil.elastic_pa_per_m, z_virgin);
  c.depth_m = depth;
  c.sinkage_m = depth - z_prev;
  c.compaction_resistance_n = w.width_m * k * (std::pow(depth, n + 1.0) - std::pow(z_prev, n + 1.0)) / (n + 1.0);
  // Contact length: the chord from the bottom of the wheel to where it enters the soil, or the
  // tyre's own patch when that is longer (a pneumatic tyre on firm soil).
  const double zc = std::min(c.sinkage_m, w.radius_m);
  c.contact_length_m = std::max(std::sqrt(std::max(zc * (2.0 * w.radius_m - zc), 0.0)), w.tyre_patch_m);
  const double area = w.width_m * c.contact_length_m;
  c.traction_limit_n = area * soil.cohesion_pa + w.load_n * std::tan(soil.friction_rad);
  const double s = std::fabs(w.slip);
  const double x = s * c.contact_length_m / soil.janosi_k_m;
  // 1 - (1 - e^-x) / x, by its series near 0 where the quotient loses its digits.
  const double shear = x < 1e-6 ? x / 2.0 : 1.0 - (1.0 - std::exp(-x)) / x;
  c.traction_n = std::copysign(c.traction_limit_n * shear, w.slip);
  c.after.compacted_depth_m = std::max(z_prev, z_virgin - rebound);
  return c;
}

}  // namespace cabsim::terrain
