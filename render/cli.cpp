#include "render/cli.hpp"

#include <fstream>
#include <iostream>
#include <memory>

#include "calibration/cab.hpp"
#include "render/channel_renderer.hpp"
#include "sim/core/cli_support.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"

namespace cabsim {

namespace {

struct ScreensOptions {
  std::string cab = "calibration/cab.toml";
  bool table = false;
};

struct PatternOptions {
  std::string cab = "calibration/cab.toml";
  std::string out = "pattern";
  int width = 640;
  int height = 360;
  std::string eye;   // x,y,z: a new eye point (cab frame)
  bool save = false;  // write the cab file back with the new eye
  bool mosaic = false;
};

calibration::CabDef read_cab(const std::string& name) {
  return calibration::load_cab(resolve_content_path(name));
}

void run_screens(const ScreensOptions& o) {
  const calibration::CabDef cab = read_cab(o.cab);
  const std::vector<calibration::ScreenFrustum> frusta = calibration::compute_frusta(cab);
  if (o.table) std::cout << calibration::screens_table(frusta);
  else std::cout << calibration::screens_json(cab, frusta).dump(2) << "\n";
}

void run_pattern(const PatternOptions& o) {
  const std::filesystem::path cab_path = resolve_content_path(o.cab);
  calibration::CabDef cab = calibration::load_cab(cab_path);
  if (o.width < 16 || o.width > 8192) throw InputError("--width " + std::to_string(o.width) + " is out of range; allowed 16..8192");
  if (o.height < 16 || o.height > 8192) throw InputError("--height " + std::to_string(o.height) + " is out of range; allowed 16..8192");
  if (!o.eye.empty()) {
    const std::vector<double> e = parse_number_list(o.eye, 3, "--eye");
    cab.eye = Eigen::Vector3d(e[0], e[1], e[2]);
    // The same checks as for the file: the eye must be in front of every screen.
    for (const auto& s : cab.screens) {
      try {
        (void)calibration::compute_frustum(s, cab.eye, cab.near, cab.far);
      } catch (const std::invalid_argument& err) {
        throw InputError("--eye " + o.eye + ": screen '" + s.name + "': " + err.what());
      }
    }
  } else if (o.save) {
    throw InputError("--save needs --eye (there is nothing changed to save)");
  }
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) throw RuntimeFailure("cannot create " + o.out + ": " + ec.message());

  render::ChannelRenderer renderer(cab, o.width, o.height);
  renderer.set_pattern(true, 0.0);
  // The cab stands on the grid at the origin, facing east (+x), its floor on the ground.
  renderer.render(Eigen::Isometry3d::Identity(), Eigen::Isometry3d::Identity());
  std::vector<std::string> files;
  if (o.mosaic) {
    const std::filesystem::path p = std::filesystem::path(o.out) / "pattern_mosaic.png";
    render::write_png(p, renderer.mosaic());
    files.push_back(p.string());
  } else {
    for (const auto& image : renderer.images()) {
      const std::filesystem::path p = std::filesystem::path(o.out) / ("pattern_" + image.name + ".png");
      render::write_png(p, image);
      files.push_back(p.string());
    }
  }
  if (o.save) {
    const std::string text = calibration::cab_to_toml(cab);
    (void)calibration::parse_cab(parse_toml_text(text, cab_path.string()));  // reads back, or nothing is written
    const std::filesystem::path tmp = cab_path.string() + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary);
      out << text;
      if (!out) throw RuntimeFailure("cannot write " + tmp.string());
    }
    std::filesystem::rename(tmp, cab_path, ec);
    if (ec) throw RuntimeFailure("cannot replace " + cab_path.string() + ": " + ec.message());
  }
  std::cout << "{\"renderer\": \"" << renderer.gl_renderer() << "\", \"files\": [";
  for (std::size_t i = 0; i < files.size(); ++i) std::cout << (i ? ", " : "") << "\"" << files[i] << "\"";
  std::cout << "]" << (o.save ? ", \"saved\": \"" + cab_path.string() + "\"" : std::string()) << "}\n";
}

}  // namespace

void register_render_commands(CLI::App& app) {
  auto screens_options = std::make_shared<ScreensOptions>();
  CLI::App* screens = app.add_subcommand("screens", "print each screen's frustum (Kooima) from the cab file as JSON");
  screens->add_option("--cab", screens_options->cab, "cab file (default calibration/cab.toml)");
  screens->add_flag("--table", screens_options->table, "a table for reading (fields of view, distances, shears) instead of the JSON");
  screens->callback([screens_options] { run_screens(*screens_options); });

  // `calibrate` may already exist (another room adds `calibrate inputs`): share it.
  CLI::App* calibrate = nullptr;
  for (CLI::App* sub : app.get_subcommands([](CLI::App* a) { return a->get_name() == "calibrate"; })) calibrate = sub;
  if (!calibrate) {
    calibrate = app.add_subcommand("calibrate", "engineer tools: screen test pattern, cab inputs");
    calibrate->require_subcommand(1);
  }
  auto pattern_options = std::make_shared<PatternOptions>();
  CLI::App* pattern = calibrate->add_subcommand(
      "pattern", "draw a world-fixed grid and the horizon through every screen into PNGs (headless, EGL)");
  pattern->add_option("--cab", pattern_options->cab, "cab file (default calibration/cab.toml)");
  pattern->add_option("--out", pattern_options->out, "output directory (default ./pattern)");
  pattern->add_option("--width", pattern_options->width, "pixels per channel (default 640)");
  pattern->add_option("--height", pattern_options->height, "pixels per channel (default 360)");
  pattern->add_option("--eye", pattern_options->eye, "move the eye point: x,y,z in the cab frame, metres");
  pattern->add_flag("--save", pattern_options->save, "write the moved eye point back into the cab file");
  pattern->add_flag("--mosaic", pattern_options->mosaic, "one PNG with the channels side by side");
  pattern->callback([pattern_options] { run_pattern(*pattern_options); });
}

}  // namespace cabsim
