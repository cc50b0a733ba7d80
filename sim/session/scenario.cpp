#include "sim/session/scenario.hpp"

#include <cmath>

#include "sim/core/paths.hpp"

namespace cabsim::session {

namespace {

struct KindDefaults {
  const char* name;
  ObjectKind kind;
  std::array<double, 3> size_m;
  double mass_kg;
};
// Sizes of the real things: a 750 mm traffic cone (EN 13422 sizes 500/750/1000 mm; 750 mm
// reaches the utility vehicle's body, whose underside is 0.6 m up; a 500 mm one would pass
// under it), a 200 l drum, a 2 m plastic road barrier (empty: 25 kg), a fixed post, a crate.
constexpr KindDefaults kKinds[] = {
    {"cone", ObjectKind::cone, {0.4, 0.4, 0.75}, 3.0},
    {"barrel", ObjectKind::barrel, {0.6, 0.6, 0.9}, 20.0},
    {"barrier", ObjectKind::barrier, {2.0, 0.4, 1.0}, 25.0},
    {"post", ObjectKind::post, {0.15, 0.15, 1.2}, 0.0},
    {"box", ObjectKind::box, {1.0, 1.0, 1.0}, 30.0},
};

ObjectDef load_object(const ConfigTable& o, std::size_t index, const std::vector<ObjectDef>& before) {
  std::vector<std::string> kind_names;
  for (const auto& k : kKinds) kind_names.push_back(k.name);
  const std::string kind = o.choice("kind", kind_names);
  const KindDefaults* d = &kKinds[0];
  for (const auto& k : kKinds)
    if (kind == k.name) d = &k;
  ObjectDef obj;
  obj.kind = d->kind;
  obj.name = o.string("name", kind + "_" + std::to_string(index));
  if (!SignalTable::valid_name(obj.name) || obj.name.find('/') != std::string::npos)
    o.fail("name", "an object name is lower snake case (letters, digits, '_'), e.g. \"cone_1\"");
  for (const ObjectDef& b : before)
    if (b.name == obj.name) o.fail("name", "object '" + obj.name + "' is defined twice");
  const std::vector<double> pos = o.reals("position_m", Range{}, 2, 2);
  obj.x_m = pos[0];
  obj.y_m = pos[1];
  obj.yaw_rad = o.real("yaw_deg", Range::between(-360.0, 360.0), 0.0) * M_PI / 180.0;
  obj.size_m = o.vec3("size_m", Range::between(0.02, 20.0), d->size_m);
  obj.mass_kg = o.real("mass_kg", Range::between(0.0, 5000.0), d->mass_kg);
  obj.enabled = o.boolean("enabled", true);
  if (o.has("joint")) {
    o.choice("joint", {"hinge"});
    obj.hinge = true;
    if (obj.mass_kg <= 0.0) o.fail("joint", "a hinged object swings: it needs mass_kg > 0");
  }
  obj.line = static_cast<int>(o.raw().source().begin.line);
  o.finish();
  return obj;
}

ConditionsDef load_conditions(const ConfigTable& c) {
  ConditionsDef d;
  d.line = static_cast<int>(c.raw().source().begin.line);
  d.visibility_m = c.real("visibility_m", Range::between(1.0, 100000.0), d.visibility_m);
  d.time_of_day_h = c.real("time_of_day_h", Range::between(0.0, 24.0), d.time_of_day_h);
  if (c.has("friction_scale")) {
    const toml::table* t = c.raw().get("friction_scale")->as_table();
    if (!t) c.fail("friction_scale", "expected a table of surface = factor, e.g. friction_scale = { asphalt_dry = 0.7 }");
    for (const auto& [k, v] : *t) {
      const auto f = v.value<double>();
      if (!f || !std::isfinite(*f) || *f <= 0.0 || *f > 2.0)
        c.fail("friction_scale", "the factor for '" + std::string(k.str()) + "' must be a number in (0, 2]");
      d.friction_scale.emplace_back(std::string(k.str()), *f);
    }
  }
  c.finish();
  return d;
}

}  // namespace

const char* object_kind_name(ObjectKind k) {
  for (const auto& d : kKinds)
    if (d.kind == k) return d.name;
  return "?";
}

RoadSurfaceDef load_road_surface(const ConfigTable& t) {
  RoadSurfaceDef r;
  r.file = t.path("file");
  if (t.has("offset_m")) {
    const auto o = t.reals("offset_m", Range::between(-1e6, 1e6), 3, 3);
    r.offset_m = {o[0], o[1], o[2]};
  }
  r.surface = t.string("surface", r.surface);
  r.vrml_up_axis = t.choice("vrml_up_axis", {"y", "z"}, r.vrml_up_axis);
  r.rdf_2d_width_m = t.real("rdf_2d_width_m", Range{0.0, 1000.0, true}, r.rdf_2d_width_m);
  t.finish();
  return r;
}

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
  for (const ConfigTable& o : root.tables("object")) s.objects.push_back(load_object(o, s.objects.size(), s.objects));
  for (const ConfigTable& r : root.tables("road_surface")) s.road_surfaces.push_back(load_road_surface(r));
  if (auto c = root.table_if("conditions")) s.conditions = load_conditions(*c);
  root.finish();
  return s;
}

}  // namespace cabsim::session
