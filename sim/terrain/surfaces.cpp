#include "sim/terrain/surfaces.hpp"

#include <cmath>

#include "sim/core/error.hpp"

namespace cabsim::terrain {

namespace {
SoilParameters read_soil(const ConfigTable& t) {
  SoilParameters s;
  s.k_c_n_per_m_n1 = t.real("k_c", Range::non_negative(), s.k_c_n_per_m_n1);
  s.k_phi_n_per_m_n2 = t.real("k_phi", Range::non_negative(), s.k_phi_n_per_m_n2);
  s.n_exponent = t.real("n", Range::between(0.1, 3.0), s.n_exponent);
  s.cohesion_pa = t.real("cohesion_pa", Range::non_negative(), s.cohesion_pa);
  s.friction_angle_deg = t.real("friction_angle_deg", Range::between(0.0, 60.0), s.friction_angle_deg);
  s.janosi_shear_m = t.real("janosi_shear_m", Range::positive(), s.janosi_shear_m);
  t.finish();
  return s;
}
}  // namespace

SurfaceTable SurfaceTable::load(const TomlDocument& doc) {
  const ConfigTable root = ConfigTable::root(doc);
  SurfaceTable table;
  for (const ConfigTable& t : root.tables("surface")) {
    Surface s;
    s.name = t.string("name");
    if (table.find(s.name)) t.fail("name", "surface '" + s.name + "' is defined twice");
    s.mu_scale = t.real("mu_scale", Range::between(0.01, 2.0));
    s.rolling_resistance = t.real("rolling_resistance", Range::between(0.0, 0.5));
    s.deformable = t.boolean("deformable", false);
    if (auto soil = t.table_if("soil")) s.soil = read_soil(*soil);
    if (s.deformable && !s.soil) t.fail("deformable", "a deformable surface needs a [surface.soil] table");
    s.paved = t.boolean("paved", false);
    const auto colour = t.vec3("map_colour", Range::between(0.0, 255.0), {128.0, 128.0, 128.0});
    for (std::size_t k = 0; k < 3; ++k) s.map_colour[k] = static_cast<int>(std::lround(colour[k]));
    t.finish();
    table.surfaces_.push_back(std::move(s));
  }
  if (table.surfaces_.empty()) root.fail("surface", "no [[surface]] defined");
  root.finish();
  return table;
}

SurfaceTable SurfaceTable::load_file(const std::filesystem::path& file) { return load(read_toml_file(file)); }

std::vector<std::string> SurfaceTable::names() const {
  std::vector<std::string> out;
  for (const auto& s : surfaces_) out.push_back(s.name);
  return out;
}

std::optional<int> SurfaceTable::find(const std::string& name) const {
  for (std::size_t i = 0; i < surfaces_.size(); ++i)
    if (surfaces_[i].name == name) return static_cast<int>(i);
  return std::nullopt;
}

int SurfaceTable::index_of(const std::string& name) const {
  if (auto i = find(name)) return *i;
  std::vector<std::string> names;
  for (const auto& s : surfaces_) names.push_back(s.name);
  throw InputError("unknown surface '" + name + "'" + did_you_mean(name, names));
}

void declare_surface_signals(SignalTable& signals, const SurfaceTable& surfaces) {
  for (const Surface& surface : surfaces.all()) {
    const std::string base = "surface/" + surface.name + "/";
    signals.add(base + "mu_scale", {.access = SignalAccess::writable, .min = 0.0, .max = 2.0, .initial = surface.mu_scale,
                                    .description = "friction scaling of the surface"});
    signals.add(base + "rolling_resistance", {.access = SignalAccess::writable, .min = 0.0, .max = 0.5,
                                              .initial = surface.rolling_resistance});
  }
}

}  // namespace cabsim::terrain
