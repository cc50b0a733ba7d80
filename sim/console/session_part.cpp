#include "sim/console/session_part.hpp"

#include <unistd.h>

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
    auto* token = run.add_option("--console-token", token_,
                                 "Console access token (default: made and printed). Every user of this machine can read it "
                                 "(ps, /proc/PID/cmdline): prefer --console-token-file or CABSIM_CONSOLE_TOKEN");
    run.add_option("--console-token-file", token_file_, "Read the console's access token from this file's first line")
        ->excludes(token);
    auto* cert = run.add_option("--console-tls-cert", tls_cert_, "Serve the console over HTTPS with this PEM certificate (chain)");
    auto* key = run.add_option("--console-tls-key", tls_key_, "The PEM private key of --console-tls-cert");
    cert->needs(key);
    key->needs(cert);
    run.add_option("--console-bind", bind_, "Address the console listens on (default 127.0.0.1)")->capture_default_str();
    run.add_option("--console-recordings", recordings_,
                   "Folder of recordings the console reviews (default: the --record file's folder)");
  }

  void attach(session::Session& s, const session::SessionRequest& request, session::SessionOffers& offers) override {
    if (request.replay() || port_ == 0) return;
    if (!console_) start(s, offers);
    console_->attach(s);
    // Where this cab's console is (the token not included), for whoever lists the session: the
    // classroom's session record reads this header key each time it publishes (every second),
    // so attaching after the classroom part is soon enough.
    s.annotate_recording("console_url", reachable_url(console_->server()));
  }

  void finish(session::Session&, const session::SessionRequest&) override {
    if (console_) console_->detach();
  }

  std::optional<session::NextSession> next_session() override {
    if (!console_ || !console_->take_reset()) return std::nullopt;
    auto scenario = console_->take_scenario();
    return session::NextSession{std::move(scenario), console_->take_exercise()};
  }

private:
  // The server outlives the sessions it serves: started with the first.
  void start(const session::Session& s, const session::SessionOffers& offers) {
    ConsoleOptions co;
    co.port = static_cast<unsigned short>(port_);
    const ChosenToken token = choose_console_token(token_, token_file_);
    co.token = token.token;
    co.bind_address = bind_;
    co.tls_cert_file = tls_cert_;
    co.tls_key_file = tls_key_;
    co.recordings_dir = recordings_.empty() ? s.options().record_file.parent_path() : std::filesystem::path(recordings_);
    std::vector<EditableConfig> configs;
    for (const session::EditableFile& f : offers.editable_files) configs.push_back(toml_file_config(f.name, f.file, f.validate, nullptr));
    if (offers.frames) co.thumbnails = frame_folder_thumbnails(offers.frames->dir, offers.frames->screens, offers.frames->every);
    if (tls_cert_.empty() && !is_loopback_address(bind_))
      std::cerr << "cabsim: note: the console on " << bind_ << " is reachable from the network over plain HTTP, its token "
                   "in clear: give --console-tls-cert and --console-tls-key for HTTPS\n";
    // The notes before the address: whoever waits for the "console at" line (a script, the
    // tests) has them by then.
    if (token.from == "--console-token")
      std::cerr << "cabsim: note: --console-token can be read by every user of this machine (ps, /proc/PID/cmdline); "
                   "give it in a file (--console-token-file) or in CABSIM_CONSOLE_TOKEN\n";
    if (!token_file_.empty() && readable_by_others(token_file_))
      std::cerr << "cabsim: note: " << token_file_ << " can be read by other users of this machine: chmod 600 it\n";
    console_ = std::make_unique<SessionConsole>(co, resolve_content_path("content/scenarios"), std::move(configs),
                                                resolve_content_path("content/exercises"));
    // A token the user gave is never printed (the terminal's output may be kept in a log); one
    // made here is, once: the instructor has no other way to learn it.
    if (token.from.empty()) std::cout << "cabsim: console at " << console_->server().url() << "\n" << std::flush;
    else std::cout << "cabsim: console at " << console_->server().url_without_token() << " (token from " << token.from << ")\n" << std::flush;
  }

  // The console's address as another machine opens it (the classroom's station links to it): a
  // console bound to every interface (0.0.0.0, ::) is named by this host's name instead.
  std::string reachable_url(const ConsoleServer& server) const {
    char name[256] = {};
    if ((bind_ != "0.0.0.0" && bind_ != "::") || gethostname(name, sizeof name - 1) != 0 || !*name) return server.url_without_token();
    return std::string(tls_cert_.empty() ? "http://" : "https://") + name + ":" + std::to_string(server.port()) + "/";
  }

  static bool readable_by_others(const std::filesystem::path& file) {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::perms p = fs::status(file, ec).permissions();
    return !ec && (p & (fs::perms::group_read | fs::perms::others_read)) != fs::perms::none;
  }

  int port_ = 0;
  std::string token_, token_file_, tls_cert_, tls_key_, bind_ = "127.0.0.1", recordings_;
  std::unique_ptr<SessionConsole> console_;
};
}  // namespace

std::unique_ptr<session::SessionPart> make_session_part() { return std::make_unique<ConsolePart>(); }

}  // namespace cabsim::console
