#pragma once
// The console as an application wires it to its sessions: one server (and token) that outlives
// the sessions it serves. A reset or a scenario chosen in the console ends the running session;
// the application then starts the next one (take_reset, take_scenario) and attaches it. Each
// attached session gets the console component, its terrain map, and the vehicle form edits
// the vehicle file that session reloads from.
#include <atomic>
#include <filesystem>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "sim/console/console_files.hpp"
#include "sim/console/console_server.hpp"

namespace cabsim::session {
class Session;
}

namespace cabsim::console {

class SessionConsole {
public:
  // Starts the server (throws as ConsoleServer::start). `extra_configs` (e.g. the washout, made
  // by toml_file_config) are applied by requesting a reload of the running session after the
  // file is written, like the vehicle's.
  // `exercises_dir`: the exercises the console offers (empty: none).
  SessionConsole(ConsoleOptions options, std::filesystem::path scenarios_dir, std::vector<EditableConfig> extra_configs = {},
                 std::filesystem::path exercises_dir = {});
  ~SessionConsole();

  // Call before the session runs; detach after it has ended.
  void attach(session::Session& s);
  void detach();
  // True once if a reset or a scenario choice ended the session.
  bool take_reset() { return reset_.exchange(false); }
  // The scenario chosen in the console, once (an exercise's, when an exercise was chosen).
  std::optional<std::filesystem::path> take_scenario();
  // The exercise file chosen in the console, once; none when a scenario alone was chosen.
  std::optional<std::filesystem::path> take_exercise();

  ConsoleServer& server() { return *server_; }

private:
  void request_reload();
  std::filesystem::path vehicle_file() const;

  std::atomic<session::Session*> current_{nullptr};
  std::atomic<bool> reset_{false};
  mutable std::mutex mutex_;  // the two paths below, written by attach and the I/O thread
  std::optional<std::filesystem::path> next_scenario_, next_exercise_;
  std::filesystem::path vehicle_file_;
  std::unique_ptr<ConsoleServer> server_;
};

}  // namespace cabsim::console
