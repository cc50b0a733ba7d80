#include "render/session_scene.hpp"

#include <algorithm>
#include <iostream>

#include <Eigen/Core>

#include "sim/core/config.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/scenario.hpp"
#include "sim/vehicle/axle_tyres.hpp"
#include "sim/vehicle/vehicle.hpp"

namespace cabsim::render {

namespace {
// The wheels where the vehicle places them (vehicle::wheel_layout), at ride height, with the
// tyre's own dimensions (a .tir's [DIMENSION] WIDTH and RIM_RADIUS).
std::vector<render::WheelDef> render_wheels(const std::vector<vehicle::WheelPlace>& layout) {
  std::vector<render::WheelDef> wheels;
  for (const vehicle::WheelPlace& place : layout) {
    render::WheelDef w;
    w.ride_compression_m = place.ride_compression_m;
    w.center_m = Eigen::Vector3d(place.centre_m[0], place.centre_m[1], place.centre_m[2]);
    w.radius_m = place.radius_m;
    w.width_m = place.width_m;
    w.rim_radius_m = place.rim_radius_m;
    wheels.push_back(w);
  }
  return wheels;
}
}  // namespace

// The scenario's objects as render/ draws them (it does not link the session).
std::vector<render::SceneObject> render_objects(const session::Session& s) {
  std::vector<render::SceneObject> out;
  for (const session::ObjectDef& o : s.scenario().objects) {
    using Shape = render::SceneObject::Shape;
    const Shape shape = o.kind == session::ObjectKind::cone     ? Shape::cone
                        : o.kind == session::ObjectKind::barrel ? Shape::barrel
                        : o.kind == session::ObjectKind::barrier ? Shape::barrier
                        : o.kind == session::ObjectKind::post   ? Shape::post
                                                                : Shape::box;
    out.push_back({shape, Eigen::Vector3d(o.size_m[0], o.size_m[1], o.size_m[2])});
  }
  return out;
}

// The terrain's material mask as the ground's colours (the mask's colours are chosen to look like
// the materials: asphalt grey, mud brown, grass green), or none when the terrain has no mask.
std::optional<terrain::RgbImage> material_colours(const session::Session& s) {
  const auto& mask = s.terrain().def().mask_png;
  if (mask.empty()) return std::nullopt;
  return terrain::load_rgb_png(mask);
}

// The body box of the vehicle file, its bottom raised so that the wheels show below it, and the wheels.
void vehicle_scene(const vehicle::VehicleDef& def, const std::vector<vehicle::WheelPlace>& layout,
                   std::vector<render::WheelDef>& wheels, render::VehicleBody& body) {
  const vehicle::ChassisDef& chassis = def.chassis;
  wheels = render_wheels(layout);
  body.center = Eigen::Vector3d(chassis.body_offset_m[0], chassis.body_offset_m[1], chassis.body_offset_m[2]);
  body.size = Eigen::Vector3d(chassis.body_size_m[0], chassis.body_size_m[1], chassis.body_size_m[2]);
  render::raise_body_above_wheels(body, wheels);
}
void vehicle_scene(session::Session& s, std::vector<render::WheelDef>& wheels, render::VehicleBody& body) {
  vehicle_scene(s.vehicle().def(), s.vehicle().layout(), wheels, body);
}

// A remote vehicle's kind drawn as the own vehicle is, from its file in this installation
// (content/vehicles/KIND.toml, as the classroom found it); one that does not load is drawn as the
// plain box, said once (a kind is loaded once).
std::optional<render::VehicleModel> vehicle_model_of(const std::string& kind) {
  const bool plain = !kind.empty() && std::all_of(kind.begin(), kind.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-';
  });
  if (!plain) return std::nullopt;  // no path can be smuggled in
  try {
    const vehicle::VehicleDef def = vehicle::load_vehicle_def(read_toml_file(resolve_content_path("content/vehicles/" + kind + ".toml")));
    render::VehicleModel model;
    vehicle_scene(def, vehicle::wheel_layout(def, vehicle::AxleTyres(def)), model.wheels, model.body);
    return model;
  } catch (const std::exception& e) {
    std::cerr << "cabsim: render: vehicle '" << kind << "': " << e.what() << "; drawn as a plain box\n";
    return std::nullopt;
  }
}
}  // namespace cabsim::render
