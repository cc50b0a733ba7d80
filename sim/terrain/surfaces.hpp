#pragma once
// The surface table: what the ground is made of, by name. The tyre file describes the tyre on
// its reference road; each surface scales its friction and adds rolling resistance. The order is
// the index the signal `wheel/N/surface` carries and `cabsim list surfaces` prints.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "sim/core/config.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::terrain {

struct SoilParameters {
  // Bekker-Wong pressure-sinkage p = (k_c / b + k_phi) z^n, Mohr-Coulomb shear limit
  // tau_max = c + p tan(phi), Janosi-Hanamoto shear modulus K.
  double k_c_n_per_m_n1 = 0.0;       // N/m^(n+1)
  double k_phi_n_per_m_n2 = 2.0e6;   // N/m^(n+2)
  double n_exponent = 1.1;
  double cohesion_pa = 0.0;
  double friction_angle_deg = 30.0;
  double janosi_shear_m = 0.01;
};

struct Surface {
  std::string name;
  double mu_scale = 1.0;                 // multiplies the tyre's friction
  double rolling_resistance = 0.012;     // coefficient, force / load
  bool deformable = false;
  std::optional<SoilParameters> soil;    // present on deformable surfaces
  bool paved = false;                    // a made road: driving off it is off-road (review)
  std::array<int, 3> map_colour{128, 128, 128};  // on the instructor console's map, sRGB 0..255
};

class SurfaceTable {
public:
  // Reads content/surfaces.toml: [[surface]] tables with name, mu_scale, rolling_resistance,
  // deformable, an optional [surface.soil], paved and map_colour. The one description of the
  // surfaces: the vehicle, the sound, the console's map and its review all take them from here.
  static SurfaceTable load(const TomlDocument& doc);
  static SurfaceTable load_file(const std::filesystem::path& file);

  const std::vector<Surface>& all() const { return surfaces_; }
  const Surface& at(int index) const { return surfaces_.at(static_cast<std::size_t>(index)); }
  int size() const { return static_cast<int>(surfaces_.size()); }
  std::vector<std::string> names() const;  // in the table's order (wheel/N/surface's index)
  std::optional<int> find(const std::string& name) const;
  // Like find, but an unknown name is an InputError naming the nearest surface.
  int index_of(const std::string& name) const;

private:
  std::vector<Surface> surfaces_;
};

// The surfaces' settings that the console and scripts change during a session, owned here:
// surface/NAME/mu_scale (0..2) and surface/NAME/rolling_resistance (0..0.5), starting at the
// table's values. Declared once per signal table, before the vehicle that reads them.
void declare_surface_signals(SignalTable& signals, const SurfaceTable& surfaces);

}  // namespace cabsim::terrain
