#include "sim/session/scenario.hpp"

#include <cmath>

#include "sim/core/paths.hpp"

namespace cabsim::session {

ScenarioDef load_scenario_def(const TomlDocument& doc) {
  const ConfigTable root = ConfigTable::root(doc);
  ScenarioDef s;
  s.title = root.string("title");
  s.terrain_file = root.path("terrain");
  s.vehicle_file = root.path("vehicle");
  s.surfaces_file = root.has("surfaces") ? root.path("surfaces") : resolve_content_path("content/surfaces.toml");
  s.duration_s = root.real("duration_s", Range{0.0, 1e6, true}, s.duration_s);
  if (auto clock = root.table_if("clock")) {
    s.clock.tick_s = clock->real("tick_s", Range{0.0, 0.1, true}, s.clock.tick_s);
    s.clock.external_step_s = clock->real("external_step_s", Range{0.0, 1.0, true}, s.clock.external_step_s);
    clock->finish();
    try {
      Clock check(s.clock);
    } catch (const InputError& e) {
      clock->fail("external_step_s", e.what());
    }
  }
  const ConfigTable start = root.table("start");
  s.start.x_m = start.real("x_m", Range{});
  s.start.y_m = start.real("y_m", Range{});
  s.start.yaw_rad = start.real("yaw_deg", Range::between(-360.0, 360.0), 0.0) * M_PI / 180.0;
  s.start.speed_mps = start.real("speed_mps", Range::between(0.0, 60.0), 0.0);
  s.engine_running = start.boolean("engine_running", true);
  start.finish();
  if (auto driver = root.table_if("course")) {
    const toml::node* points = driver->raw().get("points");
    driver->has("points");
    const toml::array* array = points ? points->as_array() : nullptr;
    if (!array || array->size() < 2) driver->fail("points", "expected an array of at least two [x, y] points");
    for (std::size_t i = 0; i < array->size(); ++i) {
      const toml::array* p = (*array)[i].as_array();
      if (!p || p->size() != 2 || !(*p)[0].is_number() || !(*p)[1].is_number())
        driver->fail("points", "point " + std::to_string(i) + " is not [x, y] in metres");
      s.course.push_back({(*p)[0].value<double>().value(), (*p)[1].value<double>().value()});
    }
    s.course_closed = driver->boolean("closed", true);
    s.target_speed_mps = driver->real("target_speed_mps", Range::between(0.0, 60.0), s.target_speed_mps);
    driver->finish();
  }
  root.finish();
  return s;
}

}  // namespace cabsim::session
