#pragma once
// What a session's scene is made of, as render/ draws it (render/ itself does not link the
// session): the scenario's objects, the terrain's colours, the vehicle's body and wheels, a remote
// vehicle kind's model. Shared by the render part (frames, video, live display) and the image
// generator (ig/), so both draw one scenario identically.
#include <optional>
#include <string>
#include <vector>

#include "render/channel_renderer.hpp"
#include "render/scene_state.hpp"
#include "sim/session/session.hpp"
#include "sim/vehicle/vehicle_def.hpp"
#include "sim/vehicle/wheel_layout.hpp"

namespace cabsim::render {

// The scenario's objects as render/ draws them, in the scenario's order.
std::vector<SceneObject> render_objects(const session::Session& s);
// The terrain's material mask as the ground's colours, or none when the terrain has no mask.
std::optional<terrain::RgbImage> material_colours(const session::Session& s);
// The body box of the vehicle file, its bottom raised so that the wheels show below it, and the wheels.
void vehicle_scene(const vehicle::VehicleDef& def, const std::vector<vehicle::WheelPlace>& layout,
                   std::vector<WheelDef>& wheels, VehicleBody& body);
void vehicle_scene(session::Session& s, std::vector<WheelDef>& wheels, VehicleBody& body);
// A remote vehicle kind's model from content/vehicles/KIND.toml of this installation, or nullopt
// (drawn as the plain box; said once on stderr).
std::optional<VehicleModel> vehicle_model_of(const std::string& kind);

}  // namespace cabsim::render
