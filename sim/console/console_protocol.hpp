#pragma once
// What the instructor console says and understands, apart from the network: the snapshot of the
// signal table the simulation hands over, the JSON it is shown as, the commands a console sends
// and their validation, the token, and the mapping of a URL path to a file of the page.
//
// Everything here is a pure function of its arguments, so it is tested without sockets.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/core/signals.hpp"

namespace cabsim::console {

// The table's metadata (names, units, access, ranges) as of one moment. Made on the simulation
// thread when the table grows, then shared read-only with the server thread.
struct SignalCatalog {
  std::uint64_t generation = 0;  // changes whenever the set of signals changes
  std::vector<SignalInfo> infos;
  std::unordered_map<std::string, std::size_t> index;

  static std::shared_ptr<const SignalCatalog> of(const SignalTable& table, std::uint64_t generation);
  const SignalInfo* find(std::string_view name) const;
};

// The values of every signal after one external step, handed over by value.
struct Snapshot {
  std::int64_t step = -1;  // -1: none yet
  double time_s = 0.0;
  std::vector<double> values;  // in catalog order
  std::shared_ptr<const SignalCatalog> catalog;
};

// Where validated commands go. Each function is called on the console's I/O thread and must be
// thread-safe and quick (Session::request_set and request_stop are). A missing function makes
// the command it serves answer "not available in this session".
// A configuration file the console edits in a form and applies live: `apply` validates the
// text with the strict loader of that file (an InputError names file, line and key; nothing is
// applied then) and, if it is good, applies it (console_configs.hpp makes these).
struct EditableConfig {
  std::string name;                              // "vehicle", "washout"
  std::function<std::filesystem::path()> file;  // thread-safe; may change with the scenario
  std::function<void(const std::string& text)> apply;
};

struct CommandSink {
  std::function<void(const std::string& signal, double value)> set;
  std::function<void()> reset;  // back to the scenario's start
  std::function<void()> stop;   // end the session
  // Restarts the session with another scenario: the file, already validated (it and the files
  // it names load). Looked up by name in scenarios_dir (*.toml).
  std::function<void(const std::filesystem::path& scenario_file)> scenario;
  std::filesystem::path scenarios_dir;
  // Restarts the session with a scored exercise ({"cmd": "exercise", "name"}): the exercise file
  // and the scenario it names, both validated. Looked up by name in exercises_dir (*.toml).
  std::function<void(const std::filesystem::path& exercise_file, const std::filesystem::path& scenario_file)> exercise;
  std::filesystem::path exercises_dir;
  std::vector<EditableConfig> configs;
  // The classroom station's {"cmd": "classroom", "action": "pause"|"resume"|"estop", "cab": ID|"*"}:
  // `classroom_cabs` lists the cab ids the station knows now (a command to another is refused),
  // `classroom` sends the validated command. Only `cabsim classroom` gives these.
  std::function<std::vector<std::string>()> classroom_cabs;
  std::function<void(const std::string& action, const std::string& cab)> classroom;
};

// Small images of the window channels, when the session renders. `png` is called on the I/O
// thread with the step of the newest snapshot, must be thread-safe, and returns a PNG's bytes
// or "" when there is no image of that channel yet.
struct ThumbnailSource {
  std::vector<std::string> channels;
  std::function<std::string(std::size_t channel, std::int64_t step)> png;
};

// [{"name", "title", "file"}] of the scenarios (*.toml) in `dir`, by name; a file that does not
// load is listed with "error" instead of "title".
nlohmann::json scenarios_json(const std::filesystem::path& dir);
// The scenario file a name stands for, checked to load with everything it names (vehicle,
// terrain, surfaces, the terrain's images present). Throws InputError: an unknown name (listing
// the known ones), a name that is not plain, or the loader's error.
std::filesystem::path validated_scenario(const std::filesystem::path& dir, const std::string& name);
// [{"name", "title", "scenario", "file"}] of the exercises (*.toml) in `dir`, by name (what
// `cabsim list exercises` lists); one that does not load is listed with "error" instead.
nlohmann::json exercises_json(const std::filesystem::path& dir);
// The exercise file a name stands for and its scenario, both checked to load (the scenario as
// validated_scenario checks it). Throws InputError like validated_scenario.
struct ChosenExercise {
  std::filesystem::path exercise_file, scenario_file;
};
ChosenExercise validated_exercise(const std::filesystem::path& dir, const std::string& name);

// {"step", "time_s", "signals": {name: value}} (non-finite values as null).
nlohmann::json state_json(const Snapshot& s);
// [{"name", "unit", "kind", "writable", "min", "max", "description"}] (infinite bounds as null).
nlohmann::json signals_json(const SignalCatalog& c);

// Validates one WebSocket text message and, if it is a valid command, passes it to the sink.
// Returns the reply: {"type": "ack", "cmd", ...} or {"type": "error", "error": "..."}; an "id"
// given with the command (a string or a number) is echoed. Never throws.
nlohmann::json handle_command(std::string_view text, const SignalCatalog* catalog, const CommandSink& sink);

// 128 random bits from std::random_device as 32 hex digits (access control, not simulation state).
std::string make_token();
// The console's token from where the user put it, in this order: a file (--console-token-file:
// its first line, without the line end; a regular file of at most 4 KiB), the command line
// (--console-token: kept, but any user of the machine reads it in ps and /proc/PID/cmdline),
// the environment (CABSIM_CONSOLE_TOKEN). A token is 8 to 256 printable ASCII characters
// without spaces; anything else is an InputError naming where it came from, never the token.
// None given: one is made (make_token) and `from` is "".
struct ChosenToken {
  std::string token;
  std::string from;  // the file, "--console-token", "CABSIM_CONSOLE_TOKEN" or ""
};
ChosenToken choose_console_token(const std::string& command_line_token, const std::filesystem::path& token_file);

// Tokens are compared by their SHA-256, in time independent of where they differ and of the
// expected token's length; the server keeps the expected token's digest.
struct TokenDigest {
  std::array<unsigned char, 32> bytes{};
};
TokenDigest token_digest(std::string_view token);
bool token_matches(std::string_view given, const TokenDigest& expected);
bool token_matches(std::string_view given, std::string_view expected);  // false if expected is empty

// True if a server bound to this address is reachable from this machine only (127.0.0.0/8, ::1);
// false for any other address, the unspecified ones (0.0.0.0, ::) and text that is no address.
bool is_loopback_address(const std::string& bind_address);

// Percent-decodes a URL component ('+' is a space only in a query); nullopt on a malformed
// escape or an encoded NUL.
std::optional<std::string> percent_decode(std::string_view s, bool plus_is_space = false);
// The value of `key` in a query string "a=1&b=2", decoded; nullopt when absent or malformed.
std::optional<std::string> query_param(std::string_view query, std::string_view key);

enum class StaticLookup { found, not_found, forbidden, bad_request };
struct StaticFile {
  StaticLookup result = StaticLookup::not_found;
  std::filesystem::path file;
};
// Maps a URL path ("/", "/app.js") to a regular file inside `root` (canonical). Refuses
// (forbidden) any path with a segment that starts with '.', a backslash, or whose canonical form
// leaves the root (a symbolic link out of it included).
StaticFile resolve_static(const std::filesystem::path& root, std::string_view url_path);
std::string_view mime_type(const std::filesystem::path& file);

}  // namespace cabsim::console
