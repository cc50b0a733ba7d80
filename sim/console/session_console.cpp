#include "sim/console/session_console.hpp"

#include "sim/console/console_component.hpp"
#include "sim/console/console_map.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/session.hpp"

namespace cabsim::console {

SessionConsole::SessionConsole(ConsoleOptions options, std::filesystem::path scenarios_dir,
                               std::vector<EditableConfig> extra_configs, std::filesystem::path exercises_dir) {
  CommandSink sink;
  sink.set = [this](const std::string& name, double v) {
    if (auto* s = current_.load()) s->request_set(name, v);
  };
  sink.stop = [this] {
    server_->set_end_reason("ended from the console");
    if (auto* s = current_.load()) s->request_stop("stopped from the console");
  };
  sink.reset = [this] {
    reset_.store(true);
    if (auto* s = current_.load()) s->request_stop("reset from the console");
  };
  sink.scenario = [this](const std::filesystem::path& file) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      next_scenario_ = file;
      next_exercise_.reset();
    }
    reset_.store(true);
    if (auto* s = current_.load()) s->request_stop("scenario changed from the console");
  };
  sink.scenarios_dir = std::move(scenarios_dir);
  if (!exercises_dir.empty()) {
    sink.exercise = [this](const std::filesystem::path& exercise, const std::filesystem::path& scenario) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        next_scenario_ = scenario;
        next_exercise_ = exercise;
      }
      reset_.store(true);
      if (auto* s = current_.load()) s->request_stop("exercise chosen from the console");
    };
    sink.exercises_dir = std::move(exercises_dir);
  }
  sink.configs.push_back(vehicle_config([this] { return vehicle_file(); }, [this] { request_reload(); }));
  for (EditableConfig& c : extra_configs) {
    auto apply = std::move(c.apply);
    c.apply = [this, apply](const std::string& text) {
      apply(text);
      request_reload();
    };
    sink.configs.push_back(std::move(c));
  }
  server_ = std::make_unique<ConsoleServer>(std::move(options), std::move(sink));
  server_->start();
}

SessionConsole::~SessionConsole() {
  current_.store(nullptr);
  server_->stop();  // no I/O-thread call reaches this object after here
}

void SessionConsole::attach(session::Session& s) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    vehicle_file_ = s.scenario().vehicle_file;
  }
  server_->set_map_json(terrain_map_json(s.terrain()).dump());
  const std::string file = s.recording_header()["scenario"].value("file", std::string());
  nlohmann::json info = {{"scenario", std::filesystem::path(file).stem().string()},
                         {"title", s.scenario().title},
                         {"vehicle", s.vehicle().def().name},
                         {"trainee", s.options().trainee.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.options().trainee)},
                         {"exercise", nullptr}};
  if (const session::ExerciseComponent* e = s.exercise())
    info["exercise"] = {{"name", std::filesystem::path(e->def().file).stem().string()}, {"title", e->def().title},
                        {"start_score", e->def().start_score}, {"pass_mark", e->def().pass_mark}};
  server_->set_session_info(std::move(info));  // also forgets the last session's exercise events
  s.manager().add_component<ConsoleComponent>(s.signals(), *server_).follow_exercise(s.exercise());
  current_.store(&s);
}

void SessionConsole::detach() { current_.store(nullptr); }

std::optional<std::filesystem::path> SessionConsole::take_scenario() {
  std::lock_guard<std::mutex> lock(mutex_);
  auto next = std::move(next_scenario_);
  next_scenario_.reset();
  return next;
}

std::optional<std::filesystem::path> SessionConsole::take_exercise() {
  std::lock_guard<std::mutex> lock(mutex_);
  auto next = std::move(next_exercise_);
  next_exercise_.reset();
  return next;
}

void SessionConsole::request_reload() {
  if (auto* s = current_.load()) s->request_reload();
}

std::filesystem::path SessionConsole::vehicle_file() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return vehicle_file_;
}

}  // namespace cabsim::console
