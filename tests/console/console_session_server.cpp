// A real session (a scenario, its virtual driver, a motion platform without a link, paced in real
// time) with the instructor console
// on an ephemeral 127.0.0.1 port: the server of the browser test, wired the way the application
// wires it (console::SessionConsole): a reset or a scenario chosen in the console ends the
// session and the next one starts under the same server, for the same trainee; an exercise chosen
// there scores the next session (as the exercise part of `cabsim run` does). Each session is recorded to
// RECORD_DIR/session-N.cbrec, the folder the console's review lists.
// Usage: console_session_server [DURATION_S [RECORD_DIR [TLS_CERT TLS_KEY]]] (with a certificate
// and key: HTTPS). Prints "CONSOLE_URL <url>" once listening; ends when stdin closes or the last
// session reaches its duration.
#include <atomic>
#include <filesystem>
#include <iostream>
#include <string>
#include <thread>

#ifdef CABSIM_TEST_MOTION
#include "motion/motion_component.hpp"
#include "motion/settings.hpp"
#endif
#include "sim/console/session_console.hpp"
#include "sim/core/config.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"
#include "sim/session/recording.hpp"
#include "sim/session/session.hpp"

int main(int argc, char** argv) {
  using namespace cabsim;
  namespace fs = std::filesystem;
  try {
    session::SessionOptions base;
    base.duration_s = argc > 1 ? std::stod(argv[1]) : 300.0;
    base.quiet = true;
    base.trainee = "Pte. Jan Novák <i>&";  // the page shows it as text, never as markup
    const fs::path record_dir = argc > 2 ? fs::path(argv[2]) : fs::path();
    if (!record_dir.empty()) fs::create_directories(record_dir);

    console::ConsoleOptions co;
    co.recordings_dir = record_dir;
    if (argc > 4) co.tls_cert_file = argv[3], co.tls_key_file = argv[4];
    console::SessionConsole console(co, resolve_content_path("content/scenarios"), {}, resolve_content_path("content/exercises"));
    std::optional<TomlDocument> exercise;  // the exercise chosen in the console, kept over resets

    std::atomic<bool> closed{false};
    std::atomic<session::Session*> current{nullptr};
    std::thread([&] {
      std::string line;
      while (std::getline(std::cin, line)) {
      }
      closed = true;
      if (auto* s = current.load()) s->request_stop();
    }).detach();
    for (int run = 0; !closed; ++run) {
      session::SessionOptions o = base;
      if (!record_dir.empty()) o.record_file = record_dir / ("session-" + std::to_string(run) + ".cbrec");
      session::Session s(o);
      // A motion platform without a link (the shipped tuning), as `run --motion` adds one before
      // the exercise: the page's platform state and actuators have something to show.
#ifdef CABSIM_TEST_MOTION
      s.manager().add_component<motion::MotionComponent>(
          s.signals(),
          motion::load_motion_settings(resolve_content_path("calibration/platform.toml"), resolve_content_path("calibration/washout.toml")),
          nullptr, s.manager().clock().external_step_s());
#endif
      if (exercise) s.add_exercise(session::document_json(*exercise));
      console.attach(s);
      if (run == 0) std::cout << "CONSOLE_URL " << console.server().url() << std::endl;  // the map is there now
      current = &s;
      if (closed) s.request_stop();
      s.run();
      current = nullptr;
      console.detach();
      std::cout << "SESSION_END " << run << " " << s.scenario().title << std::endl;
      if (!console.take_reset()) break;
      const auto next = console.take_scenario();
      const auto next_exercise = console.take_exercise();
      if (next) base.scenario_file = *next;
      if (next_exercise) exercise = read_toml_file(*next_exercise);
      else if (next) exercise.reset();
    }
    return 0;
  } catch (const InputError& e) {
    std::cerr << "console_session_server: error: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "console_session_server: " << e.what() << "\n";
    return 1;
  }
}
