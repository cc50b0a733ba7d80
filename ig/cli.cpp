#include "ig/cli.hpp"

#include <iostream>

#include "ig/image_generator.hpp"
#include "sim/core/error.hpp"

namespace cabsim {

void register_ig_commands(CLI::App& app) {
  auto o = std::make_shared<ig::IgOptions>();
  CLI::App* cmd = app.add_subcommand("ig", "Image generator: draw a classroom cab's screens from what it publishes (Cyclone DDS)");
  cmd->add_option("--classroom", o->classroom, "The classroom (DDS partition) the cab is in")->required();
  cmd->add_option("--dds-domain", o->domain, "The classroom's DDS domain id")->check(CLI::Range(0u, 232u));
  cmd->add_option("--cab", o->cab_id, "The cab whose screens are drawn (its --cab-id)")->required();
  cmd->add_option("--screen", o->screens, "The screens to draw (names in calibration/cab.toml)")
      ->required()->delimiter(',');
  cmd->add_option("--display", o->display,
                  "Where the screens are shown: window (one, side by side), windows (one per screen, placed by "
                  "calibration/cab.toml), offscreen (EGL), none")
      ->capture_default_str()->check(CLI::IsMember({"window", "windows", "offscreen", "none"}));
  cmd->add_option("--display-fps", o->display_fps, "Display frames per second at most")->capture_default_str()->check(CLI::Range(1.0, 1000.0));
  cmd->add_option("--display-size", o->display_size, "Each window channel's width and height in pixels")
      ->expected(2)->delimiter('x')->capture_default_str()->check(CLI::Range(16, 4096));
  cmd->add_option("--frames", o->frames,
                  "Write the screens of every Nth sample of the cab to this folder, at its simulation time: "
                  "frame_tSSSSS.SSSS_<screen>.png (640x360, as run --frames)");
  cmd->add_option("--frame-every", o->frame_every, "With --frames: the cab's samples whose number + 1 is a multiple of N")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--duration", o->duration_s, "Wall seconds to draw from the cab's first sample (default: until its session ends)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--wait", o->wait_s, "Seconds to wait for the cab")->capture_default_str()->check(CLI::Range(0.0, 600.0));
  cmd->add_option("--frame-log", o->frame_log,
                  "One CSV line per frame: wall clock (ns), simulation time drawn, newest sample's time and send clock");
  cmd->callback([o] {
    const std::int64_t frames = ig::run_image_generator(*o);
    std::cout << "cabsim: ig: " << frames << " frames of cab '" << o->cab_id << "'\n";
  });
}

}  // namespace cabsim
