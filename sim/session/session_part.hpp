#pragma once
// What a room adds to a session: its command-line options, and its actors and components,
// attached to each session the `run` and `replay` commands build. The rooms' parts are listed
// once, in run order, in sim/app/session_parts.cpp; run and replay build from that one list, so
// a replay has the same components (and the log the same columns) as the session it re-runs.
//
// A part lives as long as the command (a console's reset runs several sessions under one
// command); what it adds to one session it attaches in attach() and lets go in finish().
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/core/config.hpp"

namespace CLI {
class App;
}

namespace cabsim::session {

class Session;
struct Recording;
struct SessionOptions;

// How the command builds its sessions.
struct SessionRequest {
  const Recording* replaying = nullptr;  // the recording a replay re-simulates; null in a run
  bool realtime = false;                 // paced in real time (run without --fast, replay --realtime)
  bool headless = false;                 // run --headless: no window
  bool display = false;                  // an X display is there ($DISPLAY)
  bool replay() const { return replaying != nullptr; }
};

// A configuration file the instructor may edit while the session runs (the washout tuning):
// checked by its own loader, applied through the session's reload.
struct EditableFile {
  std::string name;
  std::function<std::filesystem::path()> file;
  std::function<void(const TomlDocument&)> validate;
};

// The windows' frames written to a folder every `every` external steps, a PNG per screen.
struct FrameFolder {
  std::filesystem::path dir;
  std::vector<std::string> screens;
  int every = 1;
};

// What a part attached for the parts after it in the list to use (the console's forms and
// thumbnails), made anew for each session.
struct SessionOffers {
  std::vector<EditableFile> editable_files;
  std::optional<FrameFolder> frames;
};

// After a session: another one (the console's reset), of another scenario when one is named,
// scored by an exercise when one is named too (the exercise file; `scenario` is its scenario).
struct NextSession {
  std::optional<std::filesystem::path> scenario;
  std::optional<std::filesystem::path> exercise;
};

class SessionPart {
public:
  virtual ~SessionPart() = default;
  // Its options on the `run` and the `replay` command.
  virtual void add_options(CLI::App& run, CLI::App& replay) = 0;
  // Once, before the first session is built: what the part changes in what it is built from
  // (an exercise names its scenario). Throws InputError for bad input.
  virtual void prepare(SessionOptions& /*options*/, const SessionRequest& /*request*/) {}
  // Adds what it was asked for to a session before it runs; throws InputError for bad input.
  virtual void attach(Session& session, const SessionRequest& request, SessionOffers& offers) = 0;
  // After the session has run (its summary written), before it is destroyed.
  virtual void finish(Session& /*session*/, const SessionRequest& /*request*/) {}
  // Whether the part ended the session to start another.
  virtual std::optional<NextSession> next_session() { return std::nullopt; }
  // Before the session that follows (a named scenario replaces an exercise's).
  virtual void restart(const NextSession& /*next*/) {}
};

}  // namespace cabsim::session
