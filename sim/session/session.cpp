#include "sim/session/session.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <iterator>
#include <optional>
#include <thread>

#include <BulletDynamics/Dynamics/btRigidBody.h>

#include "sim/core/crc32.hpp"
#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"
#include "sim/core/paths.hpp"
#include "sim/core/text_file.hpp"
#include "sim/session/csv_logger.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/scenario_objects.hpp"
#include "sim/session/scripted_inputs.hpp"
#include "sim/terrain/static_surface.hpp"
#include "sim/vehicle/vehicle_analysis.hpp"
#include "sim/vehicle/virtual_driver.hpp"

namespace cabsim::session {

namespace {
std::uint32_t file_crc(const std::filesystem::path& file) {
  const std::string data = read_input_file(file, 1024 * kMiB);
  return crc32_ieee(data.data(), data.size());
}

// The surface table with the scenario's [conditions] friction_scale applied (wet asphalt, say):
// each named surface's mu_scale times its factor, kept in the table's range. The surfaces
// file's text is recorded unchanged; a replay applies the same factors from the scenario text.
terrain::SurfaceTable scaled_surfaces(const TomlDocument& surfaces_doc, const ScenarioDef& scenario,
                                      const std::string& scenario_file) {
  if (scenario.conditions.friction_scale.empty()) return terrain::SurfaceTable::load(surfaces_doc);
  const terrain::SurfaceTable plain = terrain::SurfaceTable::load(surfaces_doc);
  TomlDocument scaled = surfaces_doc;
  scaled.root = std::make_shared<toml::table>(*surfaces_doc.root);
  for (const auto& [name, factor] : scenario.conditions.friction_scale) {
    if (!plain.find(name)) {
      std::vector<std::string> names;
      for (const auto& s : plain.all()) names.push_back(s.name);
      throw InputError(scenario_file, scenario.conditions.line, 1,
                       "[conditions] friction_scale: unknown surface '" + name + "'" +
                           did_you_mean(name, names));
    }
    toml::array& list = *(*scaled.root)["surface"].as_array();
    for (auto& node : list) {
      toml::table& t = *node.as_table();
      if (t["name"].value_or(std::string()) != name) continue;
      const double mu = t["mu_scale"].value_or(1.0) * factor;
      t.insert_or_assign("mu_scale", std::clamp(mu, 0.01, 2.0));
    }
  }
  return terrain::SurfaceTable::load(scaled);
}

// The virtual driver, first asked before the vehicle has published its pose (vehicle/x, y are 0
// until the first tick): its path search only moves forward, so a first look from the origin
// left it aiming at the part of the course nearest (0, 0) for the rest of the run (the slalom's
// driver went straight through the cones). The first step holds still in gear; from the second
// the driver sees where the vehicle is.
// A manual vehicle's virtual driver also works the clutch and the lever (the maneuvers' shifter),
// else it would ask for "drive" and stall at the start.
class PosedVirtualDriver final : public InputSource {
public:
  PosedVirtualDriver(const vehicle::VirtualDriverDef& def, const SignalTable& signals,
                     std::optional<vehicle::ManualShifter> shifter, double step_s)
      : driver_(def, signals), signals_(signals), shifter_(std::move(shifter)), step_s_(step_s),
        speed_(signals.resolve("vehicle/speed")), rpm_(signals.resolve("engine/rpm")) {}
  DriverInput sample(double time_s) override {
    DriverInput in;
    if (first_) {
      first_ = false;
      in.gear = 1;
      in.clutch = shifter_ ? 1.0 : 0.0;
    } else {
      in = driver_.sample(time_s);
    }
    return shifter_ ? shifter_->apply(in, signals_.value(speed_), signals_.value(rpm_), step_s_) : in;
  }

private:
  vehicle::VirtualDriver driver_;
  const SignalTable& signals_;
  std::optional<vehicle::ManualShifter> shifter_;
  double step_s_;
  SignalId speed_, rpm_;
  bool first_ = true;
};

// Brake ramp of the safe state: full brake in one second, gently, not a step.
constexpr double kSafeBrakeRatePerS = 1.0;
// The longest a failed session waits for its components to come to rest (a motion platform's
// e-stop ramp from full stroke takes about a second).
constexpr double kSafeStopLimitS = 10.0;
}  // namespace

std::filesystem::path default_output_dir(const std::filesystem::path& scenario_file) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  const std::filesystem::path base =
      std::filesystem::absolute(std::filesystem::path("cabsim-out") / (scenario_file.stem().string() + "-" + stamp));
  std::error_code ec;
  std::filesystem::create_directories(base.parent_path(), ec);
  // Creating the folder is what claims it: two sessions started in the same second never share
  // one (they overwrote each other's log, summary and recording).
  for (int n = 1; n <= 999; ++n) {
    const std::filesystem::path dir = n == 1 ? base : std::filesystem::path(base.string() + "-" + std::to_string(n));
    if (std::filesystem::create_directory(dir, ec)) return dir;
    if (ec) throw RuntimeFailure(dir.string() + ": cannot create the output folder: " + ec.message());
  }
  throw RuntimeFailure(base.string() + ": 999 output folders of this second exist already; name --log, --record and --summary");
}

vehicle::StartPose start_behind(const ScenarioDef& scenario, double behind_m) {
  vehicle::StartPose start = scenario.start;
  if (behind_m <= 0.0) return start;
  const auto& c = scenario.course;
  if (c.size() < 2) {
    start.x_m -= behind_m * std::cos(start.yaw_rad);
    start.y_m -= behind_m * std::sin(start.yaw_rad);
    return start;
  }
  // From the course point nearest the start, walk back along the polyline.
  std::size_t at = 0;
  for (std::size_t i = 1; i < c.size(); ++i)
    if (std::hypot(c[i][0] - start.x_m, c[i][1] - start.y_m) < std::hypot(c[at][0] - start.x_m, c[at][1] - start.y_m)) at = i;
  double x = c[at][0], y = c[at][1], left = behind_m;
  std::size_t i = at;
  for (std::size_t n = 0; n < 100000 && left > 0.0; ++n) {
    if (i == 0 && !scenario.course_closed) break;
    const std::size_t prev = i == 0 ? c.size() - 1 : i - 1;
    const double dx = c[i][0] - c[prev][0], dy = c[i][1] - c[prev][1], len = std::hypot(dx, dy);
    start.yaw_rad = std::atan2(dy, dx);
    if (len >= left) {
      x = c[i][0] - dx / len * left;
      y = c[i][1] - dy / len * left;
      left = 0.0;
    } else {
      left -= len;
      x = c[prev][0];
      y = c[prev][1];
      i = prev;
    }
  }
  start.x_m = x;
  start.y_m = y;
  start.pitch_rad = start.roll_rad = 0.0;  // the start's slope is the start's, not the slot's
  return start;
}

Session::Session(const SessionOptions& options) : options_(options) {
  const TomlDocument scenario_doc = read_toml_file(resolve_content_path(options.scenario_file));
  scenario_ = load_scenario_def(scenario_doc);
  scenario_.start = start_behind(scenario_, options.start_behind_m);
  if (!options.vehicle_file.empty()) scenario_.vehicle_file = resolve_content_path(options.vehicle_file);
  build(scenario_doc, read_toml_file(scenario_.vehicle_file), read_toml_file(scenario_.terrain_file),
        read_toml_file(scenario_.surfaces_file));
  if (!options.trainee.empty()) header_["trainee"] = options.trainee;
  if (!options.inputs_csv.empty()) {
    set_input_source(std::make_unique<ScriptedInputs>(load_scripted_inputs(options.inputs_csv)));
    header_["driver"] = "scripted";
  }
}

Session::Session(const Recording& recording, const SessionOptions& options) : options_(options), replaying_(&recording) {
  const nlohmann::json& h = recording.header;
  try {
    const TomlDocument scenario_doc = document_from(h.at("scenario"));
    scenario_ = load_scenario_def(scenario_doc);
    scenario_.start = start_behind(scenario_, h.value("start_behind_m", 0.0));
    build(scenario_doc, document_from(h.at("vehicle")), document_from(h.at("terrain")), document_from(h.at("surfaces")));
    cab_link_ = h.value("cab_link", false);
    options_.trainee = h.value("trainee", std::string());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("recording header is malformed: ") + e.what());
  }
}

Session::~Session() = default;

void Session::build(const TomlDocument& scenario_doc, const TomlDocument& vehicle_doc, const TomlDocument& terrain_doc,
                    const TomlDocument& surfaces_doc) {
  const vehicle::VehicleDef vehicle_def = vehicle::load_vehicle_def(vehicle_doc);
  const terrain::TerrainDef terrain_def = terrain::load_terrain_def(terrain_doc);
  terrain::SurfaceTable surfaces = scaled_surfaces(surfaces_doc, scenario_, scenario_doc.file);
  const std::uint32_t height_crc = file_crc(terrain_def.heightmap_png);
  const std::uint32_t mask_crc = terrain_def.mask_png.empty() ? 0 : file_crc(terrain_def.mask_png);
  if (replaying_) {
    const auto& t = replaying_->header.at("terrain_data");
    if (t.at("heightmap_crc").get<std::uint32_t>() != height_crc || t.at("mask_crc").get<std::uint32_t>() != mask_crc)
      throw InputError(terrain_def.heightmap_png.string(), 0, 0,
                       "the terrain's images changed since the session was recorded; the replay would differ");
  }
  terrain_ = std::make_unique<terrain::Terrain>(terrain_def, std::move(surfaces));
  const nlohmann::json road_crcs = add_road_surfaces();
  manager_ = std::make_unique<GameManager>(scenario_.clock);
  SignalTable& signals = manager_->signals();
  time_signal_ = signals.add("session/time", {.unit = "s"});
  safe_state_ = signals.add("session/safe_state", {.unit = "bool", .kind = SignalKind::boolean,
                                                   .description = "1 while the cab link is lost, e-stop or physics failed"});
  signals.add("session/estop", {.unit = "bool", .kind = SignalKind::boolean, .access = SignalAccess::writable, .min = 0,
                                .max = 1, .description = "emergency stop from the console"});
  signals.add("session/paused", {.unit = "bool", .kind = SignalKind::boolean, .access = SignalAccess::writable, .min = 0,
                                 .max = 1});
  // Conditions the render draws (fog, night); the scenario sets where they start, events change
  // them (recorded set events, so a replay sees the same fog at the same step).
  signals.add("weather/visibility_m", {.unit = "m", .access = SignalAccess::writable, .min = 1.0, .max = 100000.0,
                                       .initial = scenario_.conditions.visibility_m,
                                       .description = "fog: distance at which the scene fades out"});
  signals.add("weather/time_of_day_h", {.unit = "h", .access = SignalAccess::writable, .min = 0.0, .max = 24.0,
                                        .initial = scenario_.conditions.time_of_day_h,
                                        .description = "local solar time: 0 and 24 midnight, 12 noon"});
  estop_id_ = signals.resolve("session/estop");
  paused_id_ = signals.resolve("session/paused");

  terrain::declare_surface_signals(signals, terrain_->surfaces());
  // Run order: the physics step (which calls the vehicle's forces), then the vehicle publishes.
  physics_ = &manager_->add_game_actor<vehicle::PhysicsWorld>(*terrain_);
  vehicle_ = &manager_->add_game_actor<vehicle::Vehicle>(vehicle_def, *physics_, signals, scenario_.start);
  objects_ = &manager_->add_game_actor<ScenarioObjects>(scenario_.objects, *physics_, vehicle_->chassis(), signals);

  header_ = {{"version", 1},
             {"scenario", document_json(scenario_doc)},
             {"vehicle", document_json(vehicle_doc)},
             {"terrain", document_json(terrain_doc)},
             {"surfaces", document_json(surfaces_doc)},
             {"terrain_data", {{"heightmap_crc", height_crc}, {"mask_crc", mask_crc}, {"road_surface_crcs", road_crcs}}},
             {"duration_s", options_.duration_s.value_or(scenario_.duration_s)},
             {"driver", "virtual"}};
  const double behind_m = replaying_ ? replaying_->header.value("start_behind_m", 0.0) : options_.start_behind_m;
  if (behind_m > 0.0) header_["start_behind_m"] = behind_m;

  vehicle::VirtualDriverDef driver;
  driver.path = scenario_.course;
  driver.closed = scenario_.course_closed;
  driver.target_speed_mps = scenario_.target_speed_mps;
  driver.wheelbase_m = vehicle_def.axles.front().x_m - vehicle_def.axles.back().x_m;
  driver.max_road_wheel_angle_rad = std::max(0.1, vehicle_def.axles.front().max_steer_deg * M_PI / 180.0);
  if (driver.path.size() < 2) {  // no course: hold still
    driver.path = {{scenario_.start.x_m, scenario_.start.y_m},
                   {scenario_.start.x_m + std::cos(scenario_.start.yaw_rad), scenario_.start.y_m + std::sin(scenario_.start.yaw_rad)}};
    driver.target_speed_mps = 0.0;
    driver.closed = false;
  }
  std::optional<vehicle::ManualShifter> shifter;
  if (vehicle_def.transmission.manual())
    shifter.emplace(vehicle_def, vehicle::driven_wheel_radius_m(vehicle_def, vehicle_->tyres()), vehicle_->powertrain().state().gear);
  source_ = std::make_unique<PosedVirtualDriver>(driver, signals, std::move(shifter), scenario_.clock.external_step_s);
}

void Session::pack_far_ruts(std::int64_t step) {
  // DEXTER's merge, once a second: rut tiles beyond the driver's view distance are packed (their
  // heights kept exactly, unpacked when a wheel comes back), so a long drive in mud stays small.
  constexpr double kFarFromTheEye_m = 150.0;
  terrain::DeformationLayer* ruts = terrain_->deformation();
  const std::int64_t every = std::max<std::int64_t>(1, std::llround(1.0 / manager_->clock().external_step_s()));
  if (!ruts || step % every != 0) return;
  const btVector3 at = vehicle_->chassis().getWorldTransform().getOrigin();
  ruts->pack_far_from(static_cast<double>(at.x()), static_cast<double>(at.y()), kFarFromTheEye_m);
}

nlohmann::json Session::add_road_surfaces() {
  // Before the physics world is made: it turns the terrain's imported surfaces into bodies.
  nlohmann::json crcs = nlohmann::json::array();
  for (const RoadSurfaceDef& r : scenario_.road_surfaces) {
    terrain::StaticSurfaceOptions options;
    options.surface = r.surface;
    options.vrml_up_axis = r.vrml_up_axis;
    options.rdf_2d_width_m = r.rdf_2d_width_m;
    terrain::SurfaceMesh mesh = terrain::load_surface_mesh(r.file, options);
    for (auto& v : mesh.vertices)
      for (int k = 0; k < 3; ++k) v[static_cast<std::size_t>(k)] += r.offset_m[static_cast<std::size_t>(k)];
    terrain_->add_static_surface(std::make_shared<terrain::StaticSurface>(std::move(mesh)));
    crcs.push_back(file_crc(r.file));
  }
  if (replaying_) {
    const auto& t = replaying_->header.at("terrain_data");
    const nlohmann::json recorded = t.contains("road_surface_crcs") ? t.at("road_surface_crcs") : nlohmann::json::array();
    if (recorded != crcs)
      throw InputError(scenario_.road_surfaces.empty() ? std::string("scenario") : scenario_.road_surfaces.front().file.string(),
                       0, 0, "the scenario's road surfaces changed since the session was recorded; the replay would differ");
  }
  return crcs;
}

ExerciseComponent& Session::add_exercise(const nlohmann::json& exercise_document, std::ostream* out) {
  if (exercise_) throw std::logic_error("a session runs one exercise");
  ExerciseDef def = load_exercise_from_json(exercise_document);
  std::function<void()> stop;
  if (!replaying_) stop = [this] { request_stop("stopped by the exercise"); };
  exercise_ = &manager_->add_component<ExerciseComponent>(
      std::move(def), manager_->signals(), [this](const std::string& n, double v) { request_set(n, v); }, stop, out,
      objects_->names());
  exercise_->set_remote_vehicles(&manager_->remote_vehicles());
  exercise_->on_scoring([this](const ScoringEvent& e) {
    if (recorder_) recorder_->add_event(ChunkType::score, scoring_event_json(e));
  });
  if (!replaying_) header_["exercise"] = exercise_document;
  return *exercise_;
}

void Session::set_input_source(std::unique_ptr<InputSource> source, bool is_cab_link) {
  source_ = std::move(source);
  cab_link_ = is_cab_link;
  header_["driver"] = is_cab_link ? "cab" : "external";
}

void Session::request_stop(const std::string& why) {
  std::lock_guard<std::mutex> lock(requests_mutex_);
  if (!stop_.load()) stop_reason_ = why;
  stop_.store(true);
}

void Session::request_set(const std::string& signal, double value) {
  std::lock_guard<std::mutex> lock(requests_mutex_);
  set_requests_.emplace_back(signal, value);
}

void Session::request_reload() { reload_requested_.store(true); }

void Session::add_reloadable(const std::string& name, std::function<nlohmann::json()> reload,
                             std::function<void(const nlohmann::json&)> apply) {
  reloadables_.push_back({name, std::move(reload), std::move(apply)});
}

void Session::add_arrivals(const std::string& name, std::function<nlohmann::json()> poll,
                           std::function<void(const nlohmann::json&)> apply) {
  arrivals_.push_back({name, std::move(poll), std::move(apply)});
}

void Session::add_summary(const std::string& key, std::function<nlohmann::json()> make) {
  summary_parts_.emplace_back(key, std::move(make));
}

std::string Session::vehicle_kind() const {
  return std::filesystem::path(header_.at("vehicle").value("file", std::string())).stem().string();
}

// In a run: what each arrivals stream polls is recorded, then applied. (A replay applies the
// recorded bodies in apply_recorded_events, at the same point of the step.)
void Session::apply_arrivals(std::int64_t step) {
  for (const Arrivals& a : arrivals_) {
    nlohmann::json body = a.poll();
    if (body.is_null()) continue;
    if (recorder_) recorder_->add_event(ChunkType::arrivals, {{"step", step}, {"name", a.name}, {"body", body}});
    a.apply(body);
  }
}

void Session::record_external(const std::string& signal) {
  externals_.push_back(manager_->signals().resolve(signal));
  header_["externals"].push_back(signal);
}

namespace {
// In a replay, puts back the recorded outside values before the logger (the last component)
// reads them. It owns them there: the links that owned them in the recorded session are not part
// of a replay.
class RecordedExternals final : public Component {
public:
  RecordedExternals(SignalTable& signals, const Recording& rec) : rec_(rec) {
    for (const auto& name : rec.header["externals"])
      ids_.push_back(signals.add(name.get<std::string>(), {.description = "recorded outside value (replay)"}));
  }
  void on_external_step(const StepContext& ctx) override {
    const auto& values = rec_.inputs.at(static_cast<std::size_t>(ctx.step)).externals;
    for (std::size_t k = 0; k < ids_.size() && k < values.size(); ++k) ids_[k].set(values[k]);
  }

private:
  const Recording& rec_;
  std::vector<Signal> ids_;
};
}  // namespace

void Session::apply_requests(std::int64_t step) {
  std::vector<std::pair<std::string, double>> sets;
  {
    std::lock_guard<std::mutex> lock(requests_mutex_);
    sets.swap(set_requests_);
  }
  SignalTable& signals = manager_->signals();
  for (const auto& [name, value] : sets) {
    const auto id = signals.find(name);
    const std::string error = id ? signals.try_set(*id, value) : "unknown signal '" + name + "'";
    if (!error.empty()) {
      std::cerr << "cabsim: error: set " << name << ": " << error << "\n";
      continue;
    }
    if (recorder_) recorder_->add_event(ChunkType::set, {{"step", step}, {"signal", name}, {"value", value}});
  }
  if (reload_requested_.exchange(false)) {
    // Re-read the vehicle file; on any error the running vehicle is untouched.
    try {
      const TomlDocument doc = read_toml_file(scenario_.vehicle_file);
      vehicle_->apply_def(vehicle::load_vehicle_def(doc));
      if (recorder_) recorder_->add_event(ChunkType::reload, {{"step", step}, {"vehicle", document_json(doc)}});
      if (!options_.quiet) std::cerr << "cabsim: reloaded " << doc.file << " at t = " << manager_->clock().time_s() << " s\n";
    } catch (const InputError& e) {
      std::cerr << "cabsim: error: " << e.what() << " (reload refused; the previous vehicle stays in force)\n";
    }
    for (const Reloadable& r : reloadables_) {
      try {
        const nlohmann::json applied = r.reload();
        if (recorder_) recorder_->add_event(ChunkType::reload, {{"step", step}, {"name", r.name}, {"body", applied}});
        if (!options_.quiet) std::cerr << "cabsim: reloaded " << r.name << " at t = " << manager_->clock().time_s() << " s\n";
      } catch (const InputError& e) {
        std::cerr << "cabsim: error: " << e.what() << " (reload refused; the previous " << r.name << " stays in force)\n";
      }
    }
  }
}

void Session::apply_recorded_events(std::int64_t step) {
  const auto& events = replaying_->events;
  SignalTable& signals = manager_->signals();
  while (replay_event_ < events.size() && events[replay_event_].step <= step) {
    const RecordedEvent& e = events[replay_event_++];
    if (e.type == ChunkType::set) {
      const auto id = signals.find(e.body.at("signal").get<std::string>());
      if (id) signals.try_set(*id, e.body.at("value").get<double>());
    } else if (e.type == ChunkType::reload && e.body.contains("name")) {
      for (const Reloadable& r : reloadables_)
        if (r.name == e.body["name"].get<std::string>()) r.apply(e.body.at("body"));
    } else if (e.type == ChunkType::reload) {
      vehicle_->apply_def(vehicle::load_vehicle_def(document_from(e.body.at("vehicle"))));
    } else if (e.type == ChunkType::arrivals) {
      for (const Arrivals& a : arrivals_)
        if (a.name == e.body.at("name").get<std::string>()) a.apply(e.body.at("body"));
    }
  }
}

// One external step: its ticks, each after its input (sampled, or taken from the recording, and
// put through the safe state), then the components. `record` gets the step's inputs.
StepContext Session::run_step(std::int64_t step, bool every_tick, InputRecord& record) {
  const std::int64_t ticks = manager_->clock().ticks_per_step();
  const bool pace_ticks = every_tick && !options_.fast && !replaying_;
  const double tick_s = manager_->clock().tick_s();
  std::size_t next_change = 0;
  DriverInput current;
  bool current_ok = true;
  for (std::int64_t k = 0; k < ticks; ++k) {
    if (pace_ticks) pacer_.wait_until(manager_->clock().time_s());
    if (k > 0 && !every_tick) {
      manager_->tick();
      continue;
    }
    DriverInput in;
    bool link_ok = true;
    if (replaying_) {
      const InputRecord& r = replaying_->inputs[static_cast<std::size_t>(step)];
      if (k == 0) current = r.input, current_ok = r.link_ok;
      if (next_change < r.changes.size() && r.changes[next_change].tick_in_step == k) {
        current = r.changes[next_change].input;
        current_ok = r.changes[next_change++].link_ok;
      }
      in = current;
      link_ok = current_ok;
    } else {
      in = sanitized(source_->sample(manager_->clock().time_s()));
      link_ok = source_->link_ok();
    }
    in = apply_safe_state(in, link_ok, every_tick ? tick_s : manager_->clock().external_step_s());
    vehicle_->set_input(in);
    note_input(record, k, in, link_ok);
    manager_->tick();
  }
  return manager_->end_external_step();
}

// The recorder keeps the step's first input and each later one that differs from the one before.
void Session::note_input(InputRecord& record, std::int64_t tick_in_step, const DriverInput& in, bool link_ok) {
  if (tick_in_step == 0) {
    record.input = in;
    record.link_ok = link_ok;
    return;
  }
  const TickInput& before = record.changes.empty() ? TickInput{0, record.input, record.link_ok} : record.changes.back();
  if (before.input == in && before.link_ok == link_ok) return;
  record.changes.push_back({static_cast<std::uint16_t>(tick_in_step), in, link_ok});
}

DriverInput Session::apply_safe_state(DriverInput in, bool link_ok, double dt) {
  const bool safe = !link_ok || manager_->signals().value(estop_id_) != 0.0 || vehicle_->failed();
  safe_state_.set(safe ? 1.0 : 0.0);
  if (!safe) {
    safe_brake_ = 0.0;
    return in;
  }
  safe_brake_ = std::min(1.0, safe_brake_ + kSafeBrakeRatePerS * dt);
  in.throttle = 0.0;
  in.brake = std::max(in.brake, safe_brake_);
  return in;
}

nlohmann::json Session::make_summary(double wall_s) const {
  const double sim_s = manager_->clock().time_s();
  const SignalTable& s = manager_->signals();
  auto v = [&](const char* name) { return s.value(s.resolve(name)); };
  nlohmann::json j = {
      {"scenario", scenario_.title},
      {"vehicle", vehicle_->def().name},
      {"sim_time_s", sim_s},
      {"wall_time_s", wall_s},
      {"realtime_factor", wall_s > 0 ? nlohmann::json(sim_s / wall_s) : nlohmann::json(nullptr)},
      {"tick_s", manager_->clock().tick_s()},
      {"external_step_s", manager_->clock().external_step_s()},
      {"steps", steps_},
      {"distance_m", distance_m_},
      {"max_speed_mps", max_speed_mps_},
      {"final_pose",
       {{"x", v("vehicle/x")}, {"y", v("vehicle/y")}, {"z", v("vehicle/z")}, {"roll", v("vehicle/roll")},
        {"pitch", v("vehicle/pitch")}, {"yaw", v("vehicle/yaw")}}},
      {"physics_ok", !vehicle_->failed()},
      {"trainee", options_.trainee.empty() ? nlohmann::json(nullptr) : nlohmann::json(options_.trainee)},
  };
  if (vehicle_->failed()) j["failure"] = vehicle_->failure();
  if (!stopped_because_.empty()) j["stopped"] = stopped_because_;
  if (!output_lost_.empty()) j["output_lost"] = output_lost_;
  if (!options_.log_csv.empty()) j["log"] = options_.log_csv.string();
  if (!options_.record_file.empty()) j["recording"] = options_.record_file.string();
  if (!options_.fast) {  // how late the real-time loop woke for its ticks (or steps): the pacing's figure
    const LatenessFigures f = pacer_.lateness();
    j["pacing"] = {{"unit", sampled_every_tick_ ? "tick" : "step"},
                   {"realtime_priority", realtime_priority_},
                   {"waits", f.waits},
                   {"lateness_median_ms", f.median_ms},
                   {"lateness_p99_ms", f.p99_ms},
                   {"lateness_max_ms", f.max_ms},
                   {"lateness_max_at_s", f.max_at_s},
                   {"late_over_1ms", f.over_1ms},
                   {"late_over_10ms", f.over_10ms}};
  }
  return j;
}

// A failed output file is reported once, when it fails; then the session stops or goes on as
// the user chose (SessionOptions::on_write_error).
void Session::check_outputs() {
  for (const std::string* error : {logger_ && !logger_->ok() ? &logger_->error() : nullptr,
                                   recorder_ && !recorder_->ok() ? &recorder_->error() : nullptr}) {
    if (!error || std::find(output_lost_.begin(), output_lost_.end(), *error) != output_lost_.end()) continue;
    output_lost_.push_back(*error);
    const bool stop = options_.on_write_error == OnWriteError::stop;
    std::cerr << "cabsim: error: " << *error
              << (stop ? "; the session stops (--on-write-error stop)\n"
                       : "; the session goes on without it (--on-write-error continue)\n");
    if (stop) request_stop("output lost");
  }
}

// The session's three phases: set-up (the logger after every component, the recording's header
// complete), the loop, and the finish (the summary, written once).
nlohmann::json Session::run() {
  start_run();
  run_loop();
  return finish_run();
}

void Session::start_run() {
  SignalTable& signals = manager_->signals();
  if (replaying_ && replaying_->header.contains("externals"))
    manager_->add_component<RecordedExternals>(signals, *replaying_);
  std::vector<std::string> columns = CsvLogger::default_columns(signals);
  if (replaying_ && replaying_->header.contains("log_columns"))
    columns = replaying_->header["log_columns"].get<std::vector<std::string>>();
  // A pattern's signals may come later (a cab that joins the classroom): not an error, a note.
  for (const std::string& p : CsvLogger::add_matching_columns(signals, options_.log_signal_patterns, columns))
    if (!options_.quiet) std::cerr << "cabsim: note: --log-signals '" << printable(p) << "' matches no signal at the start; nothing logged for it\n";
  header_["log_columns"] = columns;
  if (!options_.log_csv.empty()) logger_ = &manager_->add_component<CsvLogger>(signals, options_.log_csv, columns);
  header_["cab_link"] = cab_link_;
  // A live source is sampled before every tick and the loop paced tick by tick, so that a cab's
  // line is applied within a tick of its arrival; other sources once a step, paced by the step.
  // A replay does what the recording says its session did.
  sampled_every_tick_ = replaying_ ? replaying_->header.value("input_sampling", "step") == "tick" : source_->sampled_every_tick();
  if (!replaying_) header_["input_sampling"] = sampled_every_tick_ ? "tick" : "step";
  if (!options_.record_file.empty() && !replaying_) recorder_ = std::make_unique<RecordingWriter>(options_.record_file, header_);
  // Real time: the loop at a real-time priority while it runs (RealTimePriority says why).
  if (!options_.fast && options_.realtime_priority > 0) priority_.emplace(options_.realtime_priority);
  realtime_priority_ = priority_ && priority_->active();
  if (priority_ && !realtime_priority_ && !options_.quiet) std::cerr << "cabsim: note: " << priority_->why_not() << "\n";
}

void Session::run_loop() {
  SignalTable& signals = manager_->signals();
  const double dt = manager_->clock().external_step_s();
  const double duration = replaying_ ? replaying_->inputs.size() * dt : options_.duration_s.value_or(scenario_.duration_s);
  const auto total_steps = static_cast<std::int64_t>(std::llround(duration / dt));
  const bool every_tick = sampled_every_tick_;
  wall_start_ = std::chrono::steady_clock::now();
  pacer_ = RealTimePacer(wall_start_);
  bool was_paused = false;

  for (std::int64_t step = 0; step < total_steps && !stop_.load();) {
    if (replaying_) apply_recorded_events(step);
    else apply_requests(step);
    if (signals.value(paused_id_) != 0.0 && !replaying_) {  // time stands still; the loop stays responsive
      manager_->paused_step();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
      was_paused = true;
      continue;
    }
    if (!replaying_) apply_arrivals(step);
    if (was_paused) pacer_.resume(std::chrono::steady_clock::now(), manager_->clock().time_s());
    was_paused = false;
    InputRecord record{step, {}, true, {}, {}};
    const StepContext ctx = run_step(step, every_tick, record);
    if (recorder_) {
      for (SignalId id : externals_) record.externals.push_back(signals.value(id));
      recorder_->add_input(record);
    }
    time_signal_.set(ctx.time_s);
    ++steps_;
    ++step;
    pack_far_ruts(step);
    const double speed = std::fabs(vehicle_->speed_mps());
    distance_m_ += speed * dt;
    max_speed_mps_ = std::max(max_speed_mps_, speed);
    if (vehicle_->failed()) {  // diverged physics: the session ends here, its outputs closed cleanly
      stopped_because_ = vehicle_->failure();
      break;
    }
    if (!options_.fast && !every_tick) pacer_.wait_until(manager_->clock().time_s());
    check_outputs();
  }
  if (vehicle_->failed()) {
    safe_state_.set(1.0);  // for what comes to rest now, whichever tick of its last step it failed in
    bring_to_rest();
  }
  if (stop_.load()) {
    std::lock_guard<std::mutex> lock(requests_mutex_);
    stopped_because_ = stop_reason_;
  }
  priority_.reset();  // restored after the loop, so threads started later do not inherit it
}

// Diverged physics ends the session, but what it drives is brought to rest before the links
// close: the components' on_safe_stop() once per external step, paced in real time unless
// replaying (a live platform link sees the ramp frame by frame, not one jump), for at most
// kSafeStopLimitS.
void Session::bring_to_rest() {
  const double dt = manager_->clock().external_step_s();
  const auto limit = static_cast<std::int64_t>(std::ceil(kSafeStopLimitS / dt));
  auto due = std::chrono::steady_clock::now();
  for (std::int64_t n = 1; n <= limit; ++n) {
    const bool at_rest = manager_->safe_stop_step(n);
    if (!replaying_) {  // the step's frame gets its step of time on the link, the last one too
      due += std::chrono::duration_cast<std::chrono::steady_clock::duration>(std::chrono::duration<double>(dt));
      std::this_thread::sleep_until(due);
    }
    if (at_rest) return;
  }
  std::cerr << "cabsim: error: after the physics failed, not every output came to rest within " << kSafeStopLimitS << " s\n";
}

nlohmann::json Session::finish_run() {
  const double wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start_).count();
  if (logger_) logger_->flush();
  if (recorder_) {
    nlohmann::json end = {{"steps", steps_}};
    if (exercise_) end["exercise"] = exercise_->result_json();
    recorder_->finish(end);
  }
  check_outputs();
  nlohmann::json summary = make_summary(wall_s);
  if (exercise_) summary["exercise"] = exercise_->result_json();
  for (const auto& [key, make] : summary_parts_) summary[key] = make();
  if (!options_.summary_json.empty()) write_text_file_checked(options_.summary_json, summary.dump(2) + "\n");
  return summary;
}

}  // namespace cabsim::session
