#pragma once
// A scenario: which terrain, which vehicle, where it starts, the clock, and the course the
// virtual driver follows when no one else drives. Files are TOML (content/scenarios/*.toml);
// relative paths are relative to the scenario file.
#include <array>
#include <cstdint>
#include <utility>
#include <filesystem>
#include <string>
#include <vector>

#include "sim/core/clock.hpp"
#include "sim/core/config.hpp"
#include "sim/vehicle/vehicle.hpp"
#include "sim/vehicle/virtual_driver.hpp"

namespace cabsim::session {

// A scenario object: a Bullet body on the ground (sim/session/scenario_objects.hpp builds them).
enum class ObjectKind : std::uint8_t { cone, barrel, barrier, post, box };
const char* object_kind_name(ObjectKind k);

struct ObjectDef {
  std::string name;                     // for hit("name"); default "<kind>_<N>"
  ObjectKind kind = ObjectKind::cone;
  double x_m = 0.0, y_m = 0.0;          // where its base stands (on the terrain there)
  double yaw_rad = 0.0;
  std::array<double, 3> size_m{};       // box: length, width, height; cone, barrel, post: diameter twice, height
  double mass_kg = 0.0;                 // 0: static (does not move); > 0: a free body
  bool enabled = true;                  // false: absent until an action sets object/N/enabled = 1
  bool hinge = false;                   // joint = "hinge": swings about a vertical axis at its -x end
  int line = 0;                         // in the scenario file, for messages
};

// Starting conditions the session publishes as weather/* signals (events may change them), and
// per-surface friction factors applied to the surface table when the terrain is built.
struct ConditionsDef {
  double visibility_m = 20000.0;  // fog: the distance at which things vanish; large = clear
  double time_of_day_h = 12.0;
  std::vector<std::pair<std::string, double>> friction_scale;  // surface name, factor on its mu_scale
  int line = 0;  // of [conditions], for messages
};

// An imported driving surface laid on the terrain ([[road_surface]]): a VRML terrain, an Adams
// road file, an OpenCRG road or `cabsim road` output, moved by `offset_m`. Collidable for the
// wheels and the bodies; replays check the file is unchanged.
struct RoadSurfaceDef {
  std::filesystem::path file;
  std::array<double, 3> offset_m{0.0, 0.0, 0.0};
  std::string surface = "asphalt_dry";  // surface-table name of its triangles
  std::string vrml_up_axis = "y";
  double rdf_2d_width_m = 10.0;
};

struct ScenarioDef {
  std::string title;
  std::filesystem::path terrain_file;
  std::filesystem::path surfaces_file;
  std::filesystem::path vehicle_file;
  ClockDef clock;
  double duration_s = 120.0;
  vehicle::StartPose start;
  bool engine_running = true;
  std::vector<std::array<double, 2>> course;  // the virtual driver's path
  bool course_closed = true;
  double target_speed_mps = 10.0;
  std::vector<ObjectDef> objects;  // [[object]]
  std::vector<RoadSurfaceDef> road_surfaces;  // [[road_surface]]
  ConditionsDef conditions;        // [conditions]
};

ScenarioDef load_scenario_def(const TomlDocument& doc);

}  // namespace cabsim::session
