#include "motion/session_part.hpp"

#include <iostream>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "motion/motion_component.hpp"
#include "motion/outsim_component.hpp"
#include "motion/settings.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"

namespace cabsim::motion {

namespace {
nlohmann::json read_tuning_files() {
  return nlohmann::json{{"platform", session::document_json(read_toml_file(resolve_content_path("calibration/platform.toml")))},
                        {"washout", session::document_json(read_toml_file(resolve_content_path("calibration/washout.toml")))}};
}

MotionSettings settings_of(const nlohmann::json& files) {
  return read_motion_settings(session::document_from(files.at("platform")), session::document_from(files.at("washout")));
}

// The platform geometry and washout tuning are read once here, recorded in the header and
// re-read on SIGHUP (applied smoothly by the component, recorded with the step), so a replay
// cues with the tuning the session used at each moment. `recorded` is a replay's header entry.
void add_motion(session::Session& s, const std::string& uri, const nlohmann::json* recorded) {
  const nlohmann::json files = recorded && recorded->is_object() ? *recorded : read_tuning_files();
  auto& motion = s.manager().add_component<MotionComponent>(s.signals(), settings_of(files), uri.empty() ? nullptr : uri.c_str(),
                                                            s.manager().clock().external_step_s());
  s.annotate_recording("motion", files);
  // A base in a fault state: the platform e-stopped and the session in its safe state, both as
  // recorded requests (applied at the next step), so the replay does the same.
  motion.on_base_fault([&s](const std::string& why) {
    std::cerr << "cabsim: error: motion: " << why << "; the platform is e-stopped and the session in its safe state\n";
    s.request_set("motion/command", 3.0);
    s.request_set("session/estop", 1.0);
  });
  s.add_reloadable(
      "motion tuning",
      [&motion] {
        const nlohmann::json now = read_tuning_files();
        motion.reload(settings_of(now));
        return now;
      },
      [&motion](const nlohmann::json& body) { motion.reload(settings_of(body)); });
}

// The washout form of the instructor console, checked with the platform it drives.
session::EditableFile washout_form() {
  return {"washout", [] { return resolve_content_path("calibration/washout.toml"); },
          [](const TomlDocument& doc) {
            (void)read_motion_settings(read_toml_file(resolve_content_path("calibration/platform.toml")), doc);
          }};
}

class MotionPart final : public session::SessionPart {
public:
  void add_options(CLI::App& run, CLI::App&) override {
    run.add_option("--motion", motion_, "Motion platform link: udp:HOST:PORT or serial:DEVICE[@BAUD]");
    run.add_option("--outsim", outsim_, "LFS OutSim packets of the vehicle's motion each step to udp:HOST:PORT");
  }

  // A replay cues the platform (without its link) when the recorded session had it.
  void attach(session::Session& s, const session::SessionRequest& request, session::SessionOffers& offers) override {
    if (request.replay()) {
      const nlohmann::json& header = request.replaying->header;
      if (header.contains("motion")) add_motion(s, "", &header["motion"]);
      return;
    }
    if (!motion_.empty()) {
      add_motion(s, motion_, nullptr);
      offers.editable_files.push_back(washout_form());
    }
    // OutSim: the vehicle's motion each external step, for motion software with its own washout.
    if (!outsim_.empty()) s.manager().add_component<OutSimComponent>(s.signals(), outsim_, s.manager().clock().external_step_s());
  }

private:
  std::string motion_, outsim_;
};
}  // namespace

std::unique_ptr<session::SessionPart> make_session_part() { return std::make_unique<MotionPart>(); }

}  // namespace cabsim::motion
