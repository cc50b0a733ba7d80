#include "sim/console/console_protocol.hpp"

#include <openssl/crypto.h>
#include <openssl/sha.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <random>
#include <sstream>
#include <system_error>

#include <boost/asio/ip/address.hpp>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"
#include "sim/session/exercise_def.hpp"
#include "sim/session/scenario.hpp"
#include "sim/terrain/surfaces.hpp"
#include "sim/terrain/terrain.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::console {

namespace {

using nlohmann::json;

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

const char* kind_name(SignalKind k) {
  switch (k) {
    case SignalKind::real: return "real";
    case SignalKind::integer: return "integer";
    case SignalKind::boolean: return "boolean";
  }
  return "real";
}

std::string number_text(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// Deepest nesting of [ and { outside strings: refused before parsing so that a hostile message
// cannot make the parser or the destructor recurse deeply.
std::size_t nesting_depth(std::string_view text) {
  std::size_t depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') deepest = std::max(deepest, ++depth);
    else if ((c == ']' || c == '}') && depth > 0) --depth;
  }
  return deepest;
}

constexpr std::array<std::string_view, 11> kCommands = {"pause", "resume",   "reset",  "estop",    "engage",   "stop",
                                                        "set",   "scenario", "config", "classroom", "exercise"};
constexpr const char* kCommandList = "pause, resume, reset, estop, engage, stop, set, scenario, exercise, config, classroom";

// The keys each command takes besides "cmd" and "id".
bool key_allowed(const std::string& cmd, const std::string& key) {
  if (key == "cmd" || key == "id") return true;
  if (cmd == "set") return key == "signal" || key == "value";
  if (cmd == "scenario" || cmd == "exercise") return key == "name";
  if (cmd == "config") return key == "name" || key == "text";
  if (cmd == "classroom") return key == "action" || key == "cab";
  return false;
}

// An InputError as a reply: the message, and where it points when it names a file.
void add_position(json& reply, const InputError& e) {
  if (!e.file().empty()) reply["file"] = e.file();
  if (e.line() > 0) reply["line"] = e.line();
  if (e.column() > 0) reply["column"] = e.column();
}

struct Reply {
  json id;  // null when none was given
  json error(const std::string& what) const {
    json r = {{"type", "error"}, {"error", what}};
    if (!id.is_null()) r["id"] = id;
    return r;
  }
  json ack(const std::string& cmd) const {
    json r = {{"type", "ack"}, {"cmd", cmd}};
    if (!id.is_null()) r["id"] = id;
    return r;
  }
};

// A set of a known, writable signal to a value of the right type within its range, or the
// reason it is refused. Mirrors SignalTable::try_set so that what is acknowledged is applied.
std::string check_set(const SignalCatalog& catalog, const std::string& name, double value) {
  const SignalInfo* info = catalog.find(name);
  if (!info) {
    std::vector<std::string_view> names;
    names.reserve(catalog.infos.size());
    for (const auto& i : catalog.infos) names.push_back(i.name);
    return "unknown signal '" + name + "'" + did_you_mean(name, names);
  }
  if (info->access != SignalAccess::writable) return "signal '" + name + "' is read-only";
  if (!std::isfinite(value)) return "value for '" + name + "' must be finite";
  if (info->kind == SignalKind::boolean && value != 0.0 && value != 1.0)
    return "signal '" + name + "' is boolean: value must be 0 or 1";
  if (info->kind == SignalKind::integer && value != std::floor(value))
    return "signal '" + name + "' is an integer: value " + number_text(value) + " is not whole";
  if (value < info->min || value > info->max)
    return "value " + number_text(value) + " is out of range for '" + name + "' [" + number_text(info->min) + ", " +
           number_text(info->max) + "]";
  return {};
}

json choose_scenario(const Reply& reply, const CommandSink& sink, const std::string& name) {
  if (!sink.scenario) return reply.error("choosing a scenario is not available in this session");
  std::filesystem::path file;
  try {
    file = validated_scenario(sink.scenarios_dir, name);
  } catch (const InputError& e) {
    json r = reply.error(std::string("scenario '") + name.substr(0, 64) + "' refused: " + e.what());
    add_position(r, e);
    return r;
  }
  sink.scenario(file);
  json r = reply.ack("scenario");
  r["name"] = name;
  return r;
}

json choose_exercise(const Reply& reply, const CommandSink& sink, const std::string& name) {
  if (!sink.exercise) return reply.error("choosing an exercise is not available in this session");
  ChosenExercise chosen;
  try {
    chosen = validated_exercise(sink.exercises_dir, name);
  } catch (const InputError& e) {
    json r = reply.error(std::string("exercise '") + name.substr(0, 64) + "' refused: " + e.what());
    add_position(r, e);
    return r;
  }
  sink.exercise(chosen.exercise_file, chosen.scenario_file);
  json r = reply.ack("exercise");
  r["name"] = name;
  return r;
}

json apply_config(const Reply& reply, const CommandSink& sink, const std::string& name, const std::string& text) {
  const EditableConfig* config = nullptr;
  std::string names;
  for (const auto& c : sink.configs) {
    if (c.name == name) config = &c;
    names += (names.empty() ? "" : ", ") + c.name;
  }
  if (!config || !config->apply)
    return reply.error("no editable configuration '" + name.substr(0, 64) + "'" +
                       (names.empty() ? std::string(" (none in this session)") : "; editable: " + names));
  try {
    config->apply(text);
  } catch (const InputError& e) {
    json r = reply.error(std::string("not applied: ") + e.what());
    add_position(r, e);
    return r;
  }
  json r = reply.ack("config");
  r["name"] = name;
  if (config->file) r["file"] = config->file().string();
  return r;
}

// The station's command to one cab of the classroom or to all ("*"): the action one a cab obeys,
// the cab one the station knows now.
json classroom_command(const Reply& reply, const json& msg, const CommandSink& sink) {
  if (!sink.classroom) return reply.error("classroom commands are taken by the instructor station (cabsim classroom) only");
  const auto action = msg.find("action");
  if (action == msg.end() || !action->is_string())
    return reply.error("\"classroom\" needs \"action\": \"pause\", \"resume\" or \"estop\"");
  const std::string a = action->get<std::string>();
  constexpr std::array<std::string_view, 3> kActions = {"pause", "resume", "estop"};
  if (std::find(kActions.begin(), kActions.end(), a) == kActions.end())
    return reply.error("unknown classroom action '" + a.substr(0, 64) + "'" + did_you_mean(a, kActions) + "; actions: pause, resume, estop");
  const auto cab = msg.find("cab");
  if (cab == msg.end() || !cab->is_string()) return reply.error("\"classroom\" needs \"cab\": a cab's id, or \"*\" for every cab");
  const std::string id = cab->get<std::string>();
  if (id != "*") {
    const std::vector<std::string> cabs = sink.classroom_cabs ? sink.classroom_cabs() : std::vector<std::string>{};
    if (std::find(cabs.begin(), cabs.end(), id) == cabs.end()) {
      std::string known;
      for (const auto& c : cabs) known += (known.empty() ? "" : ", ") + c;
      return reply.error("no cab '" + id.substr(0, 64) + "' in the classroom (" + (known.empty() ? std::string("no cabs now") : "cabs: " + known) +
                         "; \"*\" for every cab)");
    }
  }
  sink.classroom(a, id);
  json r = reply.ack("classroom");
  r["action"] = a;
  r["cab"] = id;
  return r;
}

json run_command(const json& msg, const SignalCatalog* catalog, const CommandSink& sink) {
  Reply reply;
  if (!msg.is_object()) return reply.error("a command is a JSON object such as {\"cmd\": \"pause\"}");
  if (const auto it = msg.find("id"); it != msg.end()) {
    if (!(it->is_string() || it->is_number()) || (it->is_string() && it->get_ref<const std::string&>().size() > 64))
      return reply.error("\"id\" must be a number or a string of at most 64 characters");
    reply.id = *it;
  }
  const auto cmd_it = msg.find("cmd");
  if (cmd_it == msg.end()) return reply.error("missing \"cmd\"");
  if (!cmd_it->is_string()) return reply.error("\"cmd\" must be a string");
  const std::string cmd = cmd_it->get<std::string>();
  bool known = false;
  for (const auto c : kCommands) known = known || c == cmd;
  if (!known) {
    return reply.error("unknown command '" + cmd.substr(0, 64) + "'" +
                       did_you_mean(cmd, kCommands) +
                       "; commands: " + kCommandList);
  }
  for (const auto& [key, value] : msg.items()) {
    if (!key_allowed(cmd, key)) return reply.error("unknown key '" + key.substr(0, 64) + "' in command '" + cmd + "'");
  }
  if (cmd == "classroom") return classroom_command(reply, msg, sink);  // the station has no signal table
  if (!catalog && cmd != "scenario" && cmd != "exercise" && cmd != "config")
    return reply.error("no simulation state yet; try again in a moment");

  auto set_signal = [&](const std::string& name, double value) -> json {
    if (!sink.set) return reply.error("setting signals is not available in this session");
    if (const std::string why = check_set(*catalog, name, value); !why.empty()) return reply.error(why);
    sink.set(name, value);
    json r = reply.ack(cmd);
    r["signal"] = name;
    r["value"] = value;
    return r;
  };

  if (cmd == "pause") return set_signal("session/paused", 1.0);
  if (cmd == "resume") return set_signal("session/paused", 0.0);
  if (cmd == "estop") return set_signal("session/estop", 1.0);
  if (cmd == "engage") return set_signal("session/estop", 0.0);
  if (cmd == "reset") {
    if (!sink.reset) return reply.error("reset is not available in this session");
    sink.reset();
    return reply.ack(cmd);
  }
  if (cmd == "stop") {
    if (!sink.stop) return reply.error("stop is not available in this session");
    sink.stop();
    return reply.ack(cmd);
  }
  if (cmd == "scenario" || cmd == "exercise" || cmd == "config") {
    const auto name_it = msg.find("name");
    if (name_it == msg.end() || !name_it->is_string()) return reply.error("\"" + cmd + "\" needs \"name\", a string");
    const std::string name = name_it->get<std::string>();
    if (cmd == "scenario") return choose_scenario(reply, sink, name);
    if (cmd == "exercise") return choose_exercise(reply, sink, name);
    const auto text = msg.find("text");
    if (text == msg.end() || !text->is_string()) return reply.error("\"config\" needs \"text\", the file's TOML text");
    return apply_config(reply, sink, name, text->get<std::string>());
  }
  // set
  const auto sig = msg.find("signal");
  if (sig == msg.end()) return reply.error("\"set\" needs \"signal\"");
  if (!sig->is_string()) return reply.error("\"signal\" must be a string");
  const auto val = msg.find("value");
  if (val == msg.end()) return reply.error("\"set\" needs \"value\"");
  double value = 0.0;
  if (val->is_boolean()) value = val->get<bool>() ? 1.0 : 0.0;
  else if (val->is_number()) value = val->get<double>();
  else return reply.error("\"value\" must be a number (or true/false)");
  const std::string name = sig->get<std::string>();
  if (name.size() > 200) return reply.error("\"signal\" is too long");
  return set_signal(name, value);
}

}  // namespace

std::shared_ptr<const SignalCatalog> SignalCatalog::of(const SignalTable& table, std::uint64_t generation) {
  auto c = std::make_shared<SignalCatalog>();
  c->generation = generation;
  c->infos.reserve(table.size());
  for (SignalId id = 0; id < table.size(); ++id) {
    c->infos.push_back(table.info(id));
    c->index.emplace(c->infos.back().name, id);
  }
  return c;
}

const SignalInfo* SignalCatalog::find(std::string_view name) const {
  const auto it = index.find(std::string(name));
  return it == index.end() ? nullptr : &infos[it->second];
}

json state_json(const Snapshot& s) {
  json signals = json::object();
  if (s.catalog) {
    const std::size_t n = std::min(s.values.size(), s.catalog->infos.size());
    for (std::size_t i = 0; i < n; ++i) signals[s.catalog->infos[i].name] = finite_or_null(s.values[i]);
  }
  return {{"step", s.step}, {"time_s", s.time_s}, {"signals", std::move(signals)}};
}

json signals_json(const SignalCatalog& c) {
  json out = json::array();
  for (const auto& i : c.infos) {
    out.push_back({{"name", i.name},
                   {"unit", i.unit},
                   {"kind", kind_name(i.kind)},
                   {"writable", i.access == SignalAccess::writable},
                   {"min", finite_or_null(i.min)},
                   {"max", finite_or_null(i.max)},
                   {"description", i.description}});
  }
  return out;
}

json handle_command(std::string_view text, const SignalCatalog* catalog, const CommandSink& sink) {
  if (nesting_depth(text) > 16) return Reply{}.error("malformed command: nested too deeply");
  json msg;
  try {
    msg = json::parse(text);
  } catch (const json::exception& e) {
    return Reply{}.error(std::string("malformed JSON: ") + library_message(e.what()));
  }
  try {
    return run_command(msg, catalog, sink);
  } catch (const std::exception& e) {  // a sink that throws: refuse, keep serving
    return Reply{}.error(std::string("command failed: ") + e.what());
  }
}

namespace {
// The *.toml files directly in `dir` (none hidden), by name; none for a missing folder.
std::vector<std::filesystem::path> toml_files(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  std::error_code ec;
  if (dir.empty() || !fs::is_directory(dir, ec)) return files;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->path().extension() == ".toml" && it->is_regular_file(ec) && it->path().filename().string().front() != '.')
      files.push_back(it->path());
  std::sort(files.begin(), files.end());
  return files;
}
}  // namespace

json scenarios_json(const std::filesystem::path& dir) {
  json out = json::array();
  for (const auto& f : toml_files(dir)) {
    json item = {{"name", f.stem().string()}, {"file", f.string()}};
    try {
      item["title"] = session::load_scenario_def(read_toml_file(f)).title;
    } catch (const InputError& e) {
      item["error"] = e.what();
    }
    out.push_back(std::move(item));
  }
  return out;
}

namespace {
// The file `name` stands for in `dir` (what: "scenario", "exercise"); an InputError listing the
// known names when it is not plain or not there.
std::filesystem::path named_file(const std::filesystem::path& dir, const std::string& name, const char* what,
                                 json (*known_list)(const std::filesystem::path&)) {
  namespace fs = std::filesystem;
  if (dir.empty()) throw InputError(std::string("this session has no ") + what + " folder");
  const bool plain = !name.empty() && name.size() <= 100 && name.front() != '.' &&
                     name.find_first_of(std::string_view("/\\\0:", 4)) == std::string::npos;
  const fs::path file = dir / (name + ".toml");
  std::error_code ec;
  if (!plain || !fs::is_regular_file(file, ec)) {
    std::string known;
    for (const auto& s : known_list(dir)) known += (known.empty() ? "" : ", ") + s["name"].get<std::string>();
    throw InputError(std::string("unknown ") + what + " (known: " + known + ")");
  }
  return file;
}

// Loads a scenario file and everything it names (vehicle, terrain, surfaces, images).
void check_scenario_loads(const std::filesystem::path& file) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const session::ScenarioDef def = session::load_scenario_def(read_toml_file(file));
  (void)vehicle::load_vehicle_def(read_toml_file(def.vehicle_file));
  const terrain::TerrainDef terrain = terrain::load_terrain_def(read_toml_file(def.terrain_file));
  (void)terrain::SurfaceTable::load_file(def.surfaces_file);
  for (const fs::path& image : {terrain.heightmap_png, terrain.mask_png})
    if (!image.empty() && !fs::is_regular_file(image, ec)) throw InputError(image.string(), 0, 0, "terrain image missing");
}
}  // namespace

std::filesystem::path validated_scenario(const std::filesystem::path& dir, const std::string& name) {
  const std::filesystem::path file = named_file(dir, name, "scenario", scenarios_json);
  check_scenario_loads(file);
  return file;
}

json exercises_json(const std::filesystem::path& dir) {
  json out = json::array();
  for (const auto& f : toml_files(dir)) {
    json item = {{"name", f.stem().string()}, {"file", f.string()}};
    try {
      const session::ExerciseDef def = session::load_exercise_file(f);
      item["title"] = def.title;
      item["scenario"] = def.scenario_file.stem().string();
    } catch (const InputError& e) {
      item["error"] = e.what();
    }
    out.push_back(std::move(item));
  }
  return out;
}

ChosenExercise validated_exercise(const std::filesystem::path& dir, const std::string& name) {
  const std::filesystem::path file = named_file(dir, name, "exercise", exercises_json);
  ChosenExercise chosen{file, session::load_exercise_file(file).scenario_file};
  check_scenario_loads(chosen.scenario_file);
  return chosen;
}

std::string make_token() {
  std::random_device rd;
  static constexpr char kHex[] = "0123456789abcdef";
  std::string t;
  for (int i = 0; i < 4; ++i) {
    std::uint32_t r = rd();
    for (int j = 0; j < 8; ++j, r >>= 4) t.push_back(kHex[r & 0xF]);
  }
  return t;
}

namespace {
// `file` names where the token came from in the message (a file, the environment's variable, the
// option); the token itself is never shown.
std::string checked_token(std::string token, const std::string& file, int line) {
  const bool printable = std::all_of(token.begin(), token.end(), [](char c) { return c > ' ' && c < 127; });
  if (token.size() < 8 || token.size() > 256 || !printable)
    throw InputError(file, line, 0, "a console token is 8 to 256 printable ASCII characters without spaces");
  return token;
}
}  // namespace

ChosenToken choose_console_token(const std::string& command_line_token, const std::filesystem::path& token_file) {
  if (!token_file.empty()) {
    const std::string text = read_input_file(token_file, 4096, "console token file");
    const std::string line = text.substr(0, text.find_first_of("\r\n"));
    if (line.empty()) throw InputError(token_file.string(), 1, 0, "the console token file's first line is empty");
    return {checked_token(line, token_file.string(), 1), token_file.string()};
  }
  if (!command_line_token.empty()) return {checked_token(command_line_token, "--console-token", 0), "--console-token"};
  if (const char* env = std::getenv("CABSIM_CONSOLE_TOKEN"); env && *env)
    return {checked_token(env, "CABSIM_CONSOLE_TOKEN", 0), "CABSIM_CONSOLE_TOKEN"};
  return {make_token(), ""};
}

TokenDigest token_digest(std::string_view token) {
  TokenDigest d;
  SHA256(reinterpret_cast<const unsigned char*>(token.data()), token.size(), d.bytes.data());
  return d;
}

// The digests compared in constant time: the time depends neither on where the tokens differ
// nor on the expected one's length (comparing lengths first would tell a guesser the length),
// and the expected digest is made once, so its length does not show in hashing time either.
bool token_matches(std::string_view given, const TokenDigest& expected) {
  const TokenDigest g = token_digest(given);
  return CRYPTO_memcmp(g.bytes.data(), expected.bytes.data(), g.bytes.size()) == 0;
}

bool token_matches(std::string_view given, std::string_view expected) {
  return !expected.empty() && token_matches(given, token_digest(expected));
}

bool is_loopback_address(const std::string& bind_address) {
  boost::system::error_code ec;
  const auto address = boost::asio::ip::make_address(bind_address, ec);
  return !ec && address.is_loopback();
}

std::optional<std::string> percent_decode(std::string_view s, bool plus_is_space) {
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%') {
      if (i + 2 >= s.size()) return std::nullopt;
      const int hi = hex(s[i + 1]), lo = hex(s[i + 2]);
      if (hi < 0 || lo < 0) return std::nullopt;
      const char c = static_cast<char>(hi * 16 + lo);
      if (c == '\0') return std::nullopt;
      out.push_back(c);
      i += 2;
    } else if (s[i] == '+' && plus_is_space) {
      out.push_back(' ');
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

std::optional<std::string> query_param(std::string_view query, std::string_view key) {
  while (!query.empty()) {
    const std::size_t amp = query.find('&');
    const std::string_view pair = query.substr(0, amp);
    const std::size_t eq = pair.find('=');
    if (pair.substr(0, eq) == key) return eq == std::string_view::npos ? std::string() : percent_decode(pair.substr(eq + 1), true);
    if (amp == std::string_view::npos) break;
    query.remove_prefix(amp + 1);
  }
  return std::nullopt;
}

StaticFile resolve_static(const std::filesystem::path& root, std::string_view url_path) {
  namespace fs = std::filesystem;
  if (url_path.empty() || url_path.front() != '/') return {StaticLookup::bad_request, {}};
  const auto decoded = percent_decode(url_path);
  if (!decoded) return {StaticLookup::bad_request, {}};
  std::string rel = decoded->substr(1);
  if (rel.empty()) rel = "index.html";
  if (rel.find('\\') != std::string::npos) return {StaticLookup::forbidden, {}};
  // Every segment must be an ordinary name: no "..", no ".", no hidden files, no empty segment.
  std::size_t start = 0;
  while (start <= rel.size()) {
    const std::size_t slash = rel.find('/', start);
    const std::string_view seg = std::string_view(rel).substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (seg.empty() || seg.front() == '.') return {StaticLookup::forbidden, {}};
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  std::error_code ec;
  const fs::path candidate = fs::weakly_canonical(root / rel, ec);
  if (ec) return {StaticLookup::not_found, {}};
  // The canonical path must lie inside the root: compare element by element.
  auto r = root.begin();
  auto c = candidate.begin();
  for (; r != root.end(); ++r, ++c) {
    if (c == candidate.end() || *r != *c) return {StaticLookup::forbidden, {}};
  }
  if (!fs::is_regular_file(candidate, ec)) return {StaticLookup::not_found, {}};
  return {StaticLookup::found, candidate};
}

std::string_view mime_type(const std::filesystem::path& file) {
  const std::string ext = file.extension().string();
  if (ext == ".html") return "text/html; charset=utf-8";
  if (ext == ".js" || ext == ".mjs") return "text/javascript; charset=utf-8";
  if (ext == ".css") return "text/css; charset=utf-8";
  if (ext == ".json") return "application/json";
  if (ext == ".png") return "image/png";
  if (ext == ".svg") return "image/svg+xml";
  if (ext == ".ico") return "image/x-icon";
  if (ext == ".txt") return "text/plain; charset=utf-8";
  return "application/octet-stream";
}

}  // namespace cabsim::console
