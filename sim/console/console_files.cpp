#include "sim/console/console_files.hpp"

#include <cstdio>
#include <fstream>
#include <iterator>
#include <system_error>

#include "sim/core/error.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::console {

namespace fs = std::filesystem;

namespace {

// Writes beside the file and renames over it: the session's reload reads the old or the new
// text, never a mixture.
void replace_file(const fs::path& file, const std::string& text) {
  const fs::path tmp = file.parent_path() / ("." + file.filename().string() + ".console-new");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out || !out.write(text.data(), static_cast<std::streamsize>(text.size())) || !out.flush())
      throw InputError(file.string(), 0, 0, "cannot write the file (not applied)");
  }
  std::error_code ec;
  // The first console edit of a file keeps what was there before as FILE.before-console, so a
  // tuning session never loses the shipped numbers (later edits keep that first copy).
  const fs::path before = file.parent_path() / (file.filename().string() + ".before-console");
  if (!fs::exists(before, ec)) fs::copy_file(file, before, ec);
  fs::rename(tmp, file, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw InputError(file.string(), 0, 0, "cannot replace the file (not applied)");
  }
}

std::string read_file(const fs::path& file, std::size_t max_bytes) {
  std::error_code ec;
  const auto size = fs::file_size(file, ec);
  if (ec || size > max_bytes) return {};
  std::ifstream in(file, std::ios::binary);
  std::string data(static_cast<std::size_t>(size), '\0');
  if (!in.read(data.data(), static_cast<std::streamsize>(size))) return {};
  return data;
}

}  // namespace

EditableConfig toml_file_config(std::string name, std::function<fs::path()> file,
                                std::function<void(const TomlDocument&)> validate, std::function<void()> applied) {
  EditableConfig c;
  c.name = std::move(name);
  c.file = file;
  c.apply = [file, validate = std::move(validate), applied = std::move(applied)](const std::string& text) {
    const fs::path path = file();
    if (text.size() > kMaxConfigBytes)
      throw InputError(path.string(), 0, 0, "text of " + std::to_string(text.size()) + " bytes: at most " +
                                                std::to_string(kMaxConfigBytes));
    const TomlDocument doc = parse_toml_text(text, path.string());
    if (validate) validate(doc);
    replace_file(path, text);
    if (applied) applied();
  };
  return c;
}

EditableConfig vehicle_config(std::function<fs::path()> file, std::function<void()> applied) {
  auto validate = [file](const TomlDocument& doc) {
    const vehicle::VehicleDef edited = vehicle::load_vehicle_def(doc);
    int present = -1;
    try {
      present = vehicle::load_vehicle_def(read_toml_file(file())).wheel_count();
    } catch (const InputError&) {  // the file on disk is broken: the edit replaces it
    }
    if (present >= 0 && edited.wheel_count() != present)
      throw InputError(doc.file, 0, 0,
                       "the edited vehicle has " + std::to_string(edited.wheel_count()) + " wheels; the running one has " +
                           std::to_string(present) + " and a reload must keep them");
  };
  return toml_file_config("vehicle", std::move(file), validate, std::move(applied));
}

ThumbnailSource frame_folder_thumbnails(fs::path dir, std::vector<std::string> screens, int frame_every) {
  ThumbnailSource t;
  t.channels = screens;
  const int every = frame_every < 1 ? 1 : frame_every;
  t.png = [dir = std::move(dir), screens = std::move(screens), every](std::size_t channel, std::int64_t step) -> std::string {
    if (channel >= screens.size()) return {};
    const std::int64_t frame = (step + 1) / every - 1;
    if (frame < 0) return {};
    char name[64];
    std::snprintf(name, sizeof name, "frame_%06lld_", static_cast<long long>(frame));
    return read_file(dir / (std::string(name) + screens[channel] + ".png"), 4 * 1024 * 1024);
  };
  return t;
}

}  // namespace cabsim::console
