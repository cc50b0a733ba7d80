#include "sim/session/report_files.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <cstdlib>
#include <fstream>
#include <thread>
#include <vector>

#include "sim/core/error.hpp"
#include "sim/session/exercise.hpp"
#include "sim/session/exercise_report.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"

extern char** environ;

namespace cabsim::session {

namespace fs = std::filesystem;

namespace {

// Chromium prints a page of a few SVGs in a second or two; a minute means it hangs (no display
// server, a locked profile).
constexpr auto kChromiumTimeout = std::chrono::seconds(60);

int wait_with_timeout(pid_t pid) {
  const auto deadline = std::chrono::steady_clock::now() + kChromiumTimeout;
  int status = 0;
  while (true) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
    if (r < 0) return -1;
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return -2;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
}

}  // namespace

std::optional<fs::path> find_chromium() {
  if (const char* forced = std::getenv("CABSIM_CHROMIUM")) {
    if (*forced == '\0') return std::nullopt;
    return fs::path(forced);
  }
  const char* path = std::getenv("PATH");
  const std::string dirs = path ? path : "/usr/bin:/bin";
  for (const char* name : {"chromium", "chromium-browser"}) {
    std::size_t start = 0;
    while (start <= dirs.size()) {
      const std::size_t end = std::min(dirs.find(':', start), dirs.size());
      const fs::path candidate = fs::path(dirs.substr(start, end - start)) / name;
      if (!candidate.parent_path().empty() && access(candidate.c_str(), X_OK) == 0) return candidate;
      start = end + 1;
    }
  }
  return std::nullopt;
}

std::string html_to_pdf(const fs::path& chromium, const fs::path& html, const fs::path& pdf) {
  char profile_template[] = "/tmp/cabsim-chromium-XXXXXX";
  if (!mkdtemp(profile_template)) return "cannot create a temporary Chromium profile directory";
  const fs::path profile = profile_template;
  // The flags for a closed network (../shared or the machine notes): without the background
  // networking ones Chromium keeps trying to reach Google's hosts at every start.
  std::vector<std::string> args = {chromium.string(),
                                   "--headless",
                                   "--no-sandbox",
                                   "--disable-gpu",
                                   "--disable-quic",
                                   "--no-first-run",
                                   "--disable-background-networking",
                                   "--disable-component-update",
                                   "--disable-sync",
                                   "--no-pdf-header-footer",
                                   "--user-data-dir=" + profile.string(),
                                   "--print-to-pdf=" + fs::absolute(pdf).string(),
                                   "file://" + fs::absolute(html).string()};
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);  // its chatter is not ours
  posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  std::string error;
  if (spawned != 0) {
    error = "cannot start " + chromium.string() + ": " + std::strerror(spawned);
  } else {
    const int rc = wait_with_timeout(pid);
    if (rc == -2) error = chromium.string() + " did not finish within 60 s";
    else if (rc != 0) error = chromium.string() + " failed (exit status " + std::to_string(rc) + ")";
  }
  std::error_code ec;
  fs::remove_all(profile, ec);
  if (error.empty()) {
    std::ifstream in(pdf, std::ios::binary);
    char magic[5] = {};
    in.read(magic, 4);
    if (std::string(magic) != "%PDF") error = chromium.string() + " wrote no PDF to " + pdf.string();
  }
  return error;
}

ReportFiles write_exercise_report(const fs::path& recording, const fs::path& out) {
  const Recording rec = read_recording(recording);
  if (!rec.header.contains("exercise"))
    throw InputError(recording.string() + ": this recording has no exercise (record it with cabsim run --exercise FILE)");
  SessionOptions o;
  o.fast = true;
  o.quiet = true;
  Session s(rec, o);
  ExerciseComponent& rescored = s.add_exercise(rec.header["exercise"]);
  auto& track = s.manager().add_component<TrackRecorder>(s.signals(), 10);
  s.run();

  ReportFiles files;
  nlohmann::json result = rescored.result_json();
  if (rec.end.is_object() && rec.end.contains("exercise")) {
    result = rec.end["exercise"];
    files.scored_from_recording = true;
  } else {
    files.note = "the recording has no end (the session was killed): scored by replaying it";
  }
  result["scored_from_recording"] = files.scored_from_recording;
  const bool want_pdf = out.extension() == ".pdf";
  files.html = want_pdf ? fs::path(out).replace_extension(".html") : out;
  {
    std::ofstream html(files.html);
    if (!html) throw RuntimeFailure("cannot write " + files.html.string());
    html << exercise_report_html(result, track.samples(), s.scenario().title,
                                 report_objects(s.scenario().objects, s.signals()), s.options().trainee);
    if (!html) throw RuntimeFailure("cannot write " + files.html.string());
  }
  if (!want_pdf) return files;
  const auto chromium = find_chromium();
  if (!chromium) {
    files.note = "no PDF: Chromium is not on this machine (apt-get install chromium); the HTML report is " +
                 files.html.string();
    return files;
  }
  const std::string error = html_to_pdf(*chromium, files.html, out);
  if (error.empty()) files.pdf = out;
  else files.note = "no PDF: " + error + "; the HTML report is " + files.html.string();
  return files;
}

}  // namespace cabsim::session
