#include "sim/terrain/soil.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cabsim::terrain {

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
