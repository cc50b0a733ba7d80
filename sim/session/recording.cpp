#include "sim/session/recording.hpp"

#include <cstring>
#include <stdexcept>
#include <fstream>
#include <iterator>

#include "sim/core/crc32.hpp"
#include "sim/core/json_number.hpp"
#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim::session {

namespace {
constexpr char kMagic[8] = {'C', 'B', 'R', 'E', 'C', '0', '0', '1'};
constexpr std::size_t kInputBytes = 8 * 4 + 4 + 2 + 1 + 1;

template <class T>
void put(std::string& out, T v) {
  char bytes[sizeof(T)];
  std::memcpy(bytes, &v, sizeof(T));  // the host is little-endian (x86-64, aarch64)
  out.append(bytes, sizeof(T));
}
template <class T>
T get(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

// One input as kInputBytes: steer, throttle, brake, clutch, gear, buttons, link_ok, flags. The
// flags byte was always written 0; kHasChanges says that the step's changes follow its externals
// (u16 count, then per change u16 tick and one input), so older files read unchanged.
constexpr std::uint8_t kHasChanges = 1;

void put_input(std::string& out, const DriverInput& in, bool link_ok, std::uint8_t flags) {
  put(out, in.steer);
  put(out, in.throttle);
  put(out, in.brake);
  put(out, in.clutch);
  put(out, static_cast<std::int32_t>(in.gear));
  put(out, in.buttons);
  put(out, static_cast<std::uint8_t>(link_ok ? 1 : 0));
  put(out, flags);
}

// Reads one input at p (kInputBytes); returns the flags byte.
std::uint8_t get_input(const char* p, DriverInput& in, bool& link_ok) {
  in.steer = get<double>(p);
  in.throttle = get<double>(p + 8);
  in.brake = get<double>(p + 16);
  in.clutch = get<double>(p + 24);
  in.gear = get<std::int32_t>(p + 32);
  in.buttons = get<std::uint16_t>(p + 36);
  link_ok = get<std::uint8_t>(p + 38) != 0;
  return get<std::uint8_t>(p + 39);
}

// A reader over one chunk's payload that refuses to run past its end.
struct PayloadReader {
  const char* p;
  std::size_t left;
  const char* take(std::size_t n) {
    if (n > left) throw std::runtime_error("input chunk size");
    const char* at = p;
    p += n;
    left -= n;
    return at;
  }
};
}  // namespace

RecordingWriter::RecordingWriter(const std::filesystem::path& file, const nlohmann::json& header)
    : file_(file, "recording") {
  file_.write(std::string_view(kMagic, sizeof kMagic));
  write_chunk(ChunkType::header, header.dump());
  file_.flush();
}

RecordingWriter::~RecordingWriter() {
  flush_inputs();
  file_.close();
}

void RecordingWriter::write_chunk(ChunkType type, const std::string& payload) {
  std::string chunk;
  put(chunk, static_cast<std::uint32_t>(type));
  put(chunk, static_cast<std::uint32_t>(payload.size()));
  chunk += payload;
  put(chunk, crc32_ieee(chunk.data(), chunk.size()));
  file_.write(chunk);
}

void RecordingWriter::flush_inputs() {
  if (pending_.empty()) return;
  std::string payload;
  put(payload, static_cast<std::uint64_t>(pending_.front().step));
  put(payload, static_cast<std::uint32_t>(pending_.size()));
  for (const InputRecord& r : pending_) {
    put_input(payload, r.input, r.link_ok, r.changes.empty() ? 0 : kHasChanges);
    for (double v : r.externals) put(payload, v);
    if (r.changes.empty()) continue;
    put(payload, static_cast<std::uint16_t>(r.changes.size()));
    for (const TickInput& c : r.changes) {
      put(payload, c.tick_in_step);
      put_input(payload, c.input, c.link_ok, 0);
    }
  }
  write_chunk(ChunkType::inputs, payload);
  file_.flush();  // in the OS's hands now: a SIGKILL of this process no longer loses it
  pending_.clear();
}

void RecordingWriter::add_input(const InputRecord& record) {
  pending_.push_back(record);
  if (pending_.size() >= kStepsPerChunk) flush_inputs();
}

void RecordingWriter::add_event(ChunkType type, const nlohmann::json& body) {
  flush_inputs();  // keep the file in step order
  if (type == ChunkType::arrivals) {
    // Every step of a classroom session has one: MessagePack (a number in 5 or 9 bytes, not 20
    // characters), flushed with the inputs rather than each on its own.
    const std::vector<std::uint8_t> packed = nlohmann::json::to_msgpack(body);
    write_chunk(type, std::string(packed.begin(), packed.end()));
    return;
  }
  write_chunk(type, body.dump());
  file_.flush();
}

void RecordingWriter::finish(const nlohmann::json& end) {
  flush_inputs();
  write_chunk(ChunkType::end, end.dump());
  file_.close();
}

namespace {
void read_changes(PayloadReader& in, InputRecord& r) {
  const std::uint16_t n = get<std::uint16_t>(in.take(2));
  for (std::uint16_t k = 0; k < n; ++k) {
    TickInput c;
    c.tick_in_step = get<std::uint16_t>(in.take(2));
    get_input(in.take(kInputBytes), c.input, c.link_ok);
    if (c.tick_in_step == 0 || (!r.changes.empty() && c.tick_in_step <= r.changes.back().tick_in_step))
      throw std::runtime_error("input changes out of tick order");
    r.changes.push_back(c);
  }
}
}  // namespace

nlohmann::json document_json(const TomlDocument& doc) { return {{"file", doc.file}, {"text", doc.text}}; }

TomlDocument document_from(const nlohmann::json& j) {
  return parse_toml_text(j.at("text").get<std::string>(), j.at("file").get<std::string>());
}

Recording read_recording(const std::filesystem::path& file) {
  const std::string data = read_input_file(file, 2048 * kMiB, "recording");
  if (data.size() < sizeof kMagic || std::memcmp(data.data(), kMagic, sizeof kMagic) != 0)
    throw InputError(file.string(), 0, 0, "not a cabsim recording (bad magic)");
  Recording rec;
  std::size_t at = sizeof kMagic;
  bool have_header = false;
  while (at < data.size()) {
    if (data.size() - at < 12) {
      rec.damage = "truncated chunk header at byte " + std::to_string(at);
      break;
    }
    const auto type = static_cast<ChunkType>(get<std::uint32_t>(data.data() + at));
    const std::uint32_t length = get<std::uint32_t>(data.data() + at + 4);
    if (data.size() - at - 8 < static_cast<std::size_t>(length) + 4) {
      rec.damage = "truncated chunk at byte " + std::to_string(at);
      break;
    }
    const std::uint32_t crc = get<std::uint32_t>(data.data() + at + 8 + length);
    if (crc != crc32_ieee(data.data() + at, 8 + static_cast<std::size_t>(length))) {
      rec.damage = "CRC mismatch in the chunk at byte " + std::to_string(at);
      break;
    }
    const char* payload = data.data() + at + 8;
    try {
      switch (type) {
        case ChunkType::header:
          rec.header = nlohmann::json::parse(payload, payload + length);
          have_header = true;
          break;
        case ChunkType::inputs: {
          PayloadReader in{payload, length};
          const auto first = static_cast<std::int64_t>(get<std::uint64_t>(in.take(8)));
          const std::uint32_t count = get<std::uint32_t>(in.take(4));
          const std::size_t externals = rec.header.contains("externals") ? rec.header["externals"].size() : 0;
          for (std::uint32_t i = 0; i < count; ++i) {
            InputRecord r;
            r.step = first + i;
            const std::uint8_t flags = get_input(in.take(kInputBytes), r.input, r.link_ok);
            for (std::size_t k = 0; k < externals; ++k) r.externals.push_back(get<double>(in.take(8)));
            if (flags & kHasChanges) read_changes(in, r);
            if (!rec.inputs.empty() && r.step != rec.inputs.back().step + 1) throw std::runtime_error("step gap");
            rec.inputs.push_back(std::move(r));
          }
          if (in.left != 0) throw std::runtime_error("input chunk size");
          break;
        }
        case ChunkType::reload:
        case ChunkType::set:
        case ChunkType::arrivals: {
          RecordedEvent e;
          e.type = type;
          e.body = type == ChunkType::arrivals ? nlohmann::json::from_msgpack(payload, payload + length)
                                               : nlohmann::json::parse(payload, payload + length);
          e.step = json_integer<std::int64_t>(e.body.at("step"));
          rec.events.push_back(std::move(e));
          break;
        }
        case ChunkType::score: {  // in events too, in file order (a replay applies nothing of it)
          RecordedEvent e;
          e.type = type;
          e.body = nlohmann::json::parse(payload, payload + length);
          e.step = json_integer<std::int64_t>(e.body.at("step"));
          rec.scoring.push_back(e.body);
          rec.events.push_back(std::move(e));
          break;
        }
        case ChunkType::end:
          rec.end = nlohmann::json::parse(payload, payload + length);
          rec.complete = true;
          break;
        default:
          throw std::runtime_error("unknown chunk type " + std::to_string(static_cast<std::uint32_t>(type)));
      }
    } catch (const std::exception& e) {
      rec.damage = std::string("malformed chunk at byte ") + std::to_string(at) + ": " + library_message(e.what());
      break;
    }
    at += 12 + length;
    if (rec.complete) break;
  }
  if (!have_header) throw InputError(file.string(), 0, 0, "recording has no intact header chunk");
  if (!rec.complete && rec.damage.empty()) rec.damage = "recording ends without an end chunk (the session was killed)";
  return rec;
}

}  // namespace cabsim::session
