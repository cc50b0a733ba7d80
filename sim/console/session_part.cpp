#include "sim/console/session_part.hpp"

#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "sim/console/session_console.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/session.hpp"

namespace cabsim::console {

namespace {
class ConsolePart final : public session::SessionPart {
public:
  void add_options(CLI::App& run, CLI::App&) override {
    run.add_option("--console", port_, "Serve the instructor console on this port")->check(CLI::Range(1, 65535));
    run.add_option("--console-token", token_, "Console access token (default: made and printed)");
    run.add_option("--console-bind", bind_, "Address the console listens on (default 127.0.0.1)")->capture_default_str();
    run.add_option("--console-recordings", recordings_,
                   "Folder of recordings the console reviews (default: the --record file's folder)");
  }

  void attach(session::Session& s, const session::SessionRequest& request, session::SessionOffers& offers) override {
    if (request.replay() || port_ == 0) return;
    if (!console_) start(s, offers);
    console_->attach(s);
  }

  void finish(session::Session&, const session::SessionRequest&) override {
    if (console_) console_->detach();
  }

  std::optional<session::NextSession> next_session() override {
    if (!console_ || !console_->take_reset()) return std::nullopt;
    return session::NextSession{console_->take_scenario()};
  }

private:
  // The server outlives the sessions it serves: started with the first.
  void start(const session::Session& s, const session::SessionOffers& offers) {
    ConsoleOptions co;
    co.port = static_cast<unsigned short>(port_);
    co.token = token_;
    co.bind_address = bind_;
    co.recordings_dir = recordings_.empty() ? s.options().record_file.parent_path() : std::filesystem::path(recordings_);
    std::vector<EditableConfig> configs;
    for (const session::EditableFile& f : offers.editable_files) configs.push_back(toml_file_config(f.name, f.file, f.validate, nullptr));
    if (offers.frames) co.thumbnails = frame_folder_thumbnails(offers.frames->dir, offers.frames->screens, offers.frames->every);
    console_ = std::make_unique<SessionConsole>(co, resolve_content_path("content/scenarios"), std::move(configs));
    std::cout << "cabsim: console at " << console_->server().url() << "\n" << std::flush;
  }

  int port_ = 0;
  std::string token_, bind_ = "127.0.0.1", recordings_;
  std::unique_ptr<SessionConsole> console_;
};
}  // namespace

std::unique_ptr<session::SessionPart> make_session_part() { return std::make_unique<ConsolePart>(); }

}  // namespace cabsim::console
