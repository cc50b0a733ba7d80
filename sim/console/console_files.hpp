#pragma once
// Files the console reads and writes beside the session: the configuration files it edits in
// its forms (validated by the file's strict loader, then written and applied through the
// session's reload path, so the recording holds the text applied and a replay applies it at the
// same step), and the window thumbnails from a folder of exported frames.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "sim/console/console_protocol.hpp"
#include "sim/core/config.hpp"

namespace cabsim::console {

// The text of a form is refused above this size (the WebSocket limit is 64 KiB).
constexpr std::size_t kMaxConfigBytes = 48 * 1024;

// A TOML file edited in a form (`file` says which, at the time of the edit): `apply` parses the text (syntax errors: InputError at the
// file's name, line and column), runs `validate` (the file's own loader), and only then
// replaces the file (written beside it and renamed, so a reader never sees half a file) and
// calls `applied` (e.g. Session::request_reload).
EditableConfig toml_file_config(std::string name, std::function<std::filesystem::path()> file,
                                std::function<void(const TomlDocument&)> validate, std::function<void()> applied);

// The vehicle file the session reloads from, checked with the vehicle loader; a vehicle with
// another wheel count than the file's present one is refused (a running vehicle keeps its
// wheels).
EditableConfig vehicle_config(std::function<std::filesystem::path()> file, std::function<void()> applied);

// The latest complete image of each window channel, from the folder where the frame export
// writes DIR/frame_NNNNNN_<screen>.png every frame_every external steps (the export runs
// before the console in the step, so frame (step+1)/frame_every - 1 is complete when a snapshot
// of that step is published). `png` returns the file's bytes, or "" when there is none yet.
ThumbnailSource frame_folder_thumbnails(std::filesystem::path dir, std::vector<std::string> screens, int frame_every);

}  // namespace cabsim::console
