#pragma once
// What the renderer draws of the simulation at one moment, read from the signal table by value:
// the one place both the frame export (on the simulation thread) and the live display (whose
// render thread gets these as snapshots) read it. A plain struct: a new thing to draw is one field
// here, one line in SceneStateReader::read(), one in interpolate() and one in SceneDrawer::draw().
//
// Signals read: vehicle/x, y, z (world: x east, y north, z up) and vehicle/roll, pitch, yaw (ISO
// 8855, R = Rz(yaw) Ry(pitch) Rx(roll), yaw from east); the instruments (vehicle/speed,
// engine/rpm, driveline/gear and the $CABOUT lamps from lamp/indicator_left|right, input/buttons
// (handbrake), brakes/abs_active, engine/oil_pressure_low, engine/fault, motion/state; missing
// ones read 0); object/N/{x, y, z,
// yaw, pitch, roll, enabled}; weather/visibility_m and weather/time_of_day_h when the session has
// them; view/free/{x, y, z, yaw, pitch} when asked for; wheel/N/{steer, compression} and the
// spin integrated from wheel/N/omega for the wheels drawn. For each remote vehicle (the
// classroom's other cabs: sim/core/remote_vehicles.hpp, picked up as they appear) under its
// signal prefix: PREFIX/x, y, z, roll, pitch, yaw (as vehicle/*), PREFIX/stale and, when its
// owner declares it, PREFIX/in_world (drawn while in the world, grey while stale; without
// in_world, drawn while not stale), and PREFIX/wheel/N/steer, travel (its suspension
// compression) and the spin integrated from PREFIX/wheel/N/spin (rad/s).
#include <array>
#include <cmath>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "render/channel_renderer.hpp"
#include "render/views.hpp"
#include "render/wheel_meshes.hpp"
#include "sim/core/game_manager.hpp"
#include "sim/core/remote_vehicles.hpp"
#include "sim/core/signals.hpp"

namespace cabsim::render {

// The free camera's writable signals (FrameExportComponent::declare_free_view_signals()).
inline constexpr std::array<const char*, 5> kFreeViewSignals = {"view/free/x", "view/free/y", "view/free/z",
                                                                 "view/free/yaw", "view/free/pitch"};

struct SceneState {
  double time_s = 0.0;  // simulation time it was read at
  Pose vehicle;
  Instruments instruments;
  std::vector<ObjectPose> objects;       // one per scenario object, in the scenario's order
  std::vector<WheelPose> wheels;         // one per wheel drawn, the vehicle's order
  std::optional<double> visibility_m;    // weather/visibility_m, when the session has it
  std::optional<double> time_of_day_h;   // weather/time_of_day_h, when the session has it
  std::array<double, 5> free_view{};     // view/free/x, y, z (m), yaw, pitch (rad)
  std::vector<RemotePose> remotes;       // one per remote vehicle, in the order they appeared
  // The remote vehicles' kinds (RemotePose::kind indexes it; [0] the unknown kind's box): only
  // ever replaced by a longer copy, never changed, so a snapshot copies the pointer and the live
  // display's render thread reads what the simulation thread built. Null while there are none.
  std::shared_ptr<const std::vector<VehicleModel>> remote_models;
};

// How the reader gets a remote vehicle kind's model: from its vehicle file (render/ does not read
// vehicle files: the render part passes one in), or nullopt (drawn as unknown_vehicle_model()).
// Called on the simulation thread when the first vehicle of that kind appears, once a kind.
using VehicleModelSource = std::function<std::optional<VehicleModel>(const std::string& kind)>;
// An empty list, for a reader of a session without remote vehicles.
const RemoteVehicles& no_remote_vehicles();

class SceneStateReader {
public:
  // Resolves every signal once. InputError when a vehicle/* pose signal, an object's or a
  // wheel's signal or (with free_view) a view/free/* signal is missing. `remote` (the game
  // manager's list, appended to on the simulation thread) is watched for new vehicles, whose
  // kinds this installation has (known_kind) are modelled by `models` (empty: all boxes).
  SceneStateReader(const SignalTable& signals, std::size_t object_count, const std::vector<WheelDef>& wheels,
                   bool free_view, const RemoteVehicles& remote = no_remote_vehicles(), VehicleModelSource models = {});
  // Once every external step, drawn or not: what is integrated over time (each wheel's spin from
  // wheel/N/omega, each remote wheel's from PREFIX/wheel/N/spin). Both this and read() first pick
  // up the remote vehicles that appeared since (InputError when one's pose signal is missing).
  void advance(const StepContext& ctx);
  // Fills `out` (its vectors keep their storage: no allocation once sized).
  void read(double time_s, SceneState& out);

private:
  Instruments read_instruments() const;
  unsigned buttons() const;
  double read(const std::optional<SignalId>& id) const { return id ? signals_.value(*id) : 0.0; }

  const SignalTable& signals_;
  std::array<SignalId, 6> pose_{};  // x, y, z, roll, pitch, yaw
  std::optional<SignalId> speed_, rpm_, gear_, buttons_, abs_, oil_, fault_, motion_state_, visibility_, time_of_day_;
  std::optional<SignalId> indicator_left_, indicator_right_;
  bool free_view_ = false;
  std::array<SignalId, 5> free_{};
  struct ObjectSignals {
    SignalId x, y, z, yaw, pitch, roll, enabled;
  };
  std::vector<ObjectSignals> objects_;
  struct WheelSignals {
    SignalId steer, omega, compression;
  };
  std::vector<WheelSignals> wheels_;
  std::vector<double> spin_rad_;                // integrated, kept within +-2 pi (float precision)

  void pick_up_remotes();
  std::size_t model_index(const RemoteVehicle& v);
  const RemoteVehicles& remote_list_;
  VehicleModelSource model_source_;
  std::shared_ptr<const std::vector<VehicleModel>> models_;  // [0] the unknown kind's
  std::vector<std::string> model_kinds_;                     // the kind of each of models_ ("" for [0])
  struct RemoteWheel {
    std::optional<SignalId> steer, spin, travel;  // none past the wheels its owner declares
    double spin_rad = 0.0;
  };
  struct RemoteSignals {
    std::size_t kind = 0;
    std::array<SignalId, 6> pose{};  // x, y, z, roll, pitch, yaw
    SignalId stale;
    std::optional<SignalId> in_world;  // the classroom's: a stale cab is held in the world a while
    std::vector<RemoteWheel> wheels;  // one per wheel of its model
  };
  std::vector<RemoteSignals> remotes_;
};

// The state at time_s between two snapshots a (earlier) and b (later), clamped to [a, b]:
// positions linear, attitudes by slerp (so a yaw across +-pi turns the short way), speed and rpm
// linear, the time of day the short way round 24 h, a wheel's steer and travel linear and its
// spin the short way round; the gear, lamps and object visibility are the nearer snapshot's (a
// lamp does not half light). b alone when b is not later than a or the
// object lists differ. Remote vehicles as the own one; one that appeared in b, or came into or
// left the world between the two, is b's or the nearer snapshot's.
SceneState interpolate(const SceneState& a, const SceneState& b, double time_s);
// Roll, pitch, yaw of the slerp between two poses' attitudes (fraction 0..1), position linear.
Pose interpolate_pose(const Pose& a, const Pose& b, double fraction);

// How a state is drawn: the view (driver's channels, one screen's, chase, fixed, free), the cab's
// eye in the vehicle and the body's box (the cameras aim at its centre). The fixed camera's post
// is placed from the first pose drawn, then it only turns.
class SceneDrawer {
public:
  SceneDrawer(ViewKind view, const ViewRig& rig, const VehicleBody& body, const Eigen::Vector3d& eye_offset)
      : view_(view), rig_(rig), body_(body), eye_offset_(eye_offset) {}
  // Sets the instruments, object and remote vehicle poses, fog and time of day, then renders the view.
  void draw(ChannelRenderer& renderer, const SceneState& state);

private:
  ViewKind view_;
  ViewRig rig_;
  VehicleBody body_;
  Eigen::Vector3d eye_offset_;
  std::optional<Eigen::Vector3d> fixed_post_;
};

}  // namespace cabsim::render
