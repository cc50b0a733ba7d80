#pragma once
// Soft soil under a wheel: Bekker-Wong pressure-sinkage, compaction resistance, Mohr-Coulomb shear
// strength with the Janosi-Hanamoto shear-displacement law, and compaction memory so that a second
// pass over the same rut sinks less. Pure functions: the caller owns the soil state of each place.
//
//   pressure-sinkage     p = (k_c / b + k_phi) z^n                       (Bekker; b = wheel width)
//   static rigid wheel   z0 = (3 W / ((3 - n)(k_c + b k_phi) sqrt(D)))^(2 / (2n + 1))
//   compaction work      R_c = b (k_c / b + k_phi) (z1^(n+1) - z0^(n+1)) / (n + 1)
//   shear strength       tau_max = c + sigma tan(phi)                    (Mohr-Coulomb)
//   thrust               H = (A c + W tan(phi)) (1 - K / (s L) (1 - exp(-s L / K)))  (Janosi-Hanamoto)
#include <optional>
#include <vector>

#include "sim/terrain/surfaces.hpp"

namespace cabsim::terrain {

// The defaults are about Chrono's soft SCM soil (scm_soft.json: Bekker Kphi 2e6, Kc 0, n 1.1, Mohr
// cohesion 0 and friction 30 deg, Janosi 0.01 m, elastic stiffness 4e7). A session's soils come
// from the surface table (content/surfaces.toml).
struct SoilParams {
  double k_c = 0.0;            // Bekker cohesive modulus, Pa / m^(n-1)
  double k_phi = 2e6;          // Bekker frictional modulus, Pa / m^n
  double n = 1.1;              // Bekker sinkage exponent
  double cohesion_pa = 0.0;    // Mohr-Coulomb cohesion c
  double friction_rad = 0.5236;  // Mohr-Coulomb internal friction angle phi
  double janosi_k_m = 0.01;    // Janosi-Hanamoto shear deformation modulus K
  double elastic_pa_per_m = 4e7;  // unloading stiffness: the rut springs back by p / this
};

// The soil model's parameters of each surface of the table (Bekker-Wong, Mohr-Coulomb,
// Janosi-Hanamoto as the table gives them), by surface index; empty where the surface is not
// deformable or has no soil.
std::vector<std::optional<SoilParams>> soil_by_surface(const SurfaceTable& surfaces);

// What the soil under one place remembers: how deep it has been pressed for good (plastic, below
// the undisturbed surface, after the elastic spring-back). A rut of that depth is what the
// deformation layer shows.
struct SoilState {
  double compacted_depth_m = 0.0;
};

struct WheelOnSoil {
  double radius_m = 0.45;
  double width_m = 0.3;
  double load_n = 10000.0;     // vertical load on the soil
  double slip = 0.0;           // longitudinal slip ratio, 0 free rolling, 1 spinning in place
  double tyre_patch_m = 0.0;   // a pneumatic tyre's own contact length (0 = rigid wheel)
};

struct SoilContact {
  double sinkage_m = 0.0;            // below the current (possibly rutted) surface
  double depth_m = 0.0;              // bottom of the wheel below the undisturbed surface
  double contact_length_m = 0.0;     // ground contact length L
  double pressure_pa = 0.0;          // Bekker pressure at the bottom of the rut
  double compaction_resistance_n = 0.0;  // rolling resistance from making (deepening) the rut
  double traction_limit_n = 0.0;     // Mohr-Coulomb limit A c + W tan(phi)
  double traction_n = 0.0;           // Janosi-Hanamoto thrust at the given slip
  SoilState after;                   // the soil's state once the wheel has passed
};

// Throws std::invalid_argument for a wheel with non-positive radius or width or a negative load.
SoilContact wheel_on_soil(const SoilParams& soil, const SoilState& state, const WheelOnSoil& wheel);

// Bekker's static sinkage of a rigid wheel on undisturbed soil (the closed form above).
double bekker_static_sinkage(const SoilParams& soil, double radius_m, double width_m, double load_n);

}  // namespace cabsim::terrain
