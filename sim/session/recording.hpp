#pragma once
// Session recordings: append-only, chunked, each chunk with a CRC-32, flushed at least once per
// simulated second, so a session killed with SIGKILL loses at most its last second and what was
// written still replays.
//
// File: the 8 bytes "CBREC001", then chunks of
//   u32 type | u32 payload length | payload | u32 CRC-32 of (type, length, payload)
// all little-endian. Types: header (JSON: the scenario and every configuration file's text as it
// was loaded, so a replay does not depend on files edited since), inputs (the DriverInput applied
// at each external step, binary), reload (JSON: a configuration file re-read during the run and
// the step it was applied at), set (JSON: a signal written from outside, e.g. by the console),
// score (JSON: an exercise's scoring event as it happened: step, t, x, y, criterion, what,
// penalty), arrivals (MessagePack of the same JSON form: what came from other machines before a step and
// was applied at it, e.g. the classroom's samples of other cabs: step, name, body) and end (JSON: the step count and, for
// an exercise, its result). An input record is the step's input (40 bytes) followed by one
// double per name in the header's "externals" list.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/core/config.hpp"
#include "sim/core/driver_input.hpp"
#include "sim/core/output_file.hpp"

namespace cabsim::session {

// A configuration file's text as a recording holds it ({"file", "text"}), and back: a replay
// parses the text as it was, under the file's name (for messages and relative paths).
nlohmann::json document_json(const TomlDocument& doc);
TomlDocument document_from(const nlohmann::json& j);

enum class ChunkType : std::uint32_t { header = 1, inputs = 2, reload = 3, set = 4, end = 5, score = 6, arrivals = 7 };

// An input that took over at a later tick of its step (a live source is sampled every tick).
struct TickInput {
  std::uint16_t tick_in_step = 0;  // 1 .. ticks_per_step - 1
  DriverInput input;
  bool link_ok = true;
};

struct InputRecord {
  std::int64_t step = 0;
  DriverInput input;  // applied from the step's first tick
  bool link_ok = true;
  // Values that came from outside the simulation during the step (the cab link's state and
  // counters), in the order the header's "externals" names them; a replay restores them.
  std::vector<double> externals;
  // Where the input changed within the step, in tick order; empty for a source sampled once a
  // step. (Stored only when there are some: files without them read as before.)
  std::vector<TickInput> changes;
};

struct RecordedEvent {  // reload, set or arrivals, applied before the step it names; or score
  std::int64_t step = 0;
  ChunkType type = ChunkType::set;
  nlohmann::json body;
};

// Every write is checked: after a failure (a full disk) ok() is false, error() names the file and
// the reason, and nothing more is written, so the file stays an intact, replayable prefix.
class RecordingWriter {
public:
  RecordingWriter(const std::filesystem::path& file, const nlohmann::json& header);
  ~RecordingWriter();
  bool ok() const { return file_.ok(); }
  const std::string& error() const { return file_.error(); }
  void add_input(const InputRecord& record);
  void add_event(ChunkType type, const nlohmann::json& body);
  void finish(const nlohmann::json& end);
  static constexpr std::size_t kStepsPerChunk = 50;  // well under a second at any step length

private:
  void write_chunk(ChunkType type, const std::string& payload);
  void flush_inputs();
  CheckedFile file_;
  std::vector<InputRecord> pending_;
};

struct Recording {
  nlohmann::json header;
  std::vector<InputRecord> inputs;
  std::vector<RecordedEvent> events;   // reload, set, arrivals (what a replay applies) and score, in file order
  std::vector<nlohmann::json> scoring;  // the score chunks' bodies alone, in order
  nlohmann::json end;                   // the end chunk's body, null when incomplete
  bool complete = false;        // an end chunk was read
  std::string damage;           // why reading stopped early, "" when complete
};

// Reads as much as is intact. A file that is not a recording at all is an InputError.
Recording read_recording(const std::filesystem::path& file);

}  // namespace cabsim::session
