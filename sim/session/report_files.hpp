#pragma once
// `cabsim report RECORDING --out FILE`: the trainee's report of a recorded exercise, as a
// self-contained HTML page and, when the out file ends in .pdf, a PDF printed from that page by
// Debian's headless Chromium (the only HTML-to-PDF converter on these machines; a hand-written
// PDF writer for SVG plots was rejected as a second renderer to keep in step).
//
// The score and the scoring events are the recording's own (its score chunks and end chunk):
// the report does not re-score. The recording is replayed once for the track and the plots; a
// recording without an end chunk (a killed session) is re-scored by that replay instead.
#include <filesystem>
#include <optional>
#include <string>

namespace cabsim::session {

struct ReportFiles {
  std::filesystem::path html;
  std::filesystem::path pdf;  // empty when none was written
  std::string note;           // why there is no PDF, or where the score came from
  bool scored_from_recording = false;
};

// Writes the report. `out`: FILE.html, or FILE.pdf (then FILE.html is written beside it and
// converted). Throws InputError for a recording without an exercise.
ReportFiles write_exercise_report(const std::filesystem::path& recording, const std::filesystem::path& out);

// The Chromium to print with: $CABSIM_CHROMIUM if set (empty: none), else chromium or
// chromium-browser on PATH.
std::optional<std::filesystem::path> find_chromium();
// Prints `html` to `pdf` with headless Chromium; "" on success, else why not.
std::string html_to_pdf(const std::filesystem::path& chromium, const std::filesystem::path& html,
                        const std::filesystem::path& pdf);

}  // namespace cabsim::session
