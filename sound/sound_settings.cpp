#include "sound/sound_settings.hpp"

#include <algorithm>

namespace cabsim::sound {

int channel_count(SpeakerLayout layout) {
  switch (layout) {
    case SpeakerLayout::stereo: return 2;
    case SpeakerLayout::quad: return 4;
    case SpeakerLayout::surround51: return 6;
  }
  return 2;
}

const char* layout_name(SpeakerLayout layout) {
  switch (layout) {
    case SpeakerLayout::stereo: return "stereo";
    case SpeakerLayout::quad: return "quad";
    case SpeakerLayout::surround51: return "5.1";
  }
  return "stereo";
}

SoundSettings parse_sound_settings(const TomlDocument& doc) {
  const ConfigTable root = ConfigTable::root(doc);
  SoundSettings s;
  const std::string layout = root.choice("layout", {"stereo", "quad", "5.1"}, std::string("stereo"));
  s.layout = layout == "quad" ? SpeakerLayout::quad : layout == "5.1" ? SpeakerLayout::surround51 : SpeakerLayout::stereo;
  s.sample_rate = static_cast<int>(root.integer("sample_rate", 8000, 192000, s.sample_rate));
  s.device = root.string("device", s.device);
  s.master_gain = root.real("master_gain", Range::between(0.0, 4.0), s.master_gain);
  if (const auto g = root.table_if("gain")) {
    const Range r = Range::between(0.0, 4.0);
    SoundGains& d = s.gains;
    d.engine = g->real("engine", r, d.engine);
    d.exhaust = g->real("exhaust", r, d.exhaust);
    d.starter = g->real("starter", r, d.starter);
    d.stall = g->real("stall", r, d.stall);
    d.squeal = g->real("squeal", r, d.squeal);
    d.rolling = g->real("rolling", r, d.rolling);
    d.wind = g->real("wind", r, d.wind);
    d.impact = g->real("impact", r, d.impact);
    d.whine = g->real("whine", r, d.whine);
    g->finish();
  }
  if (const auto t = root.table_if("squeal")) {
    s.squeal_slip_onset = t->real("slip_onset", Range::between(0.0, 2.0), s.squeal_slip_onset);
    s.squeal_slip_full = t->real("slip_full", Range::between(0.0, 4.0), s.squeal_slip_full);
    s.squeal_min_speed_mps = t->real("min_speed_mps", Range::non_negative(), s.squeal_min_speed_mps);
    if (s.squeal_slip_full <= s.squeal_slip_onset) t->fail("slip_full", "must be greater than slip_onset");
    t->finish();
  }
  if (const auto t = root.table_if("rolling")) {
    s.rolling_full_speed_mps = t->real("full_speed_mps", Range::positive(), s.rolling_full_speed_mps);
    t->finish();
  }
  if (const auto t = root.table_if("wind")) {
    s.wind_full_speed_mps = t->real("full_speed_mps", Range::positive(), s.wind_full_speed_mps);
    t->finish();
  }
  if (const auto t = root.table_if("impact")) {
    s.impact_min_ns = t->real("min_ns", Range::non_negative(), s.impact_min_ns);
    s.impact_full_ns = t->real("full_ns", Range::positive(), s.impact_full_ns);
    s.impact_retrigger_s = t->real("retrigger_s", Range::non_negative(), s.impact_retrigger_s);
    if (s.impact_full_ns <= s.impact_min_ns) t->fail("full_ns", "must be greater than min_ns");
    t->finish();
  }
  if (const auto t = root.table_if("whine")) {
    s.whine_teeth = static_cast<int>(t->integer("teeth", 1, 200, s.whine_teeth));
    s.whine_fade_in_hz = t->real("fade_in_hz", Range::non_negative(), s.whine_fade_in_hz);
    s.whine_full_hz = t->real("full_hz", Range::positive(), s.whine_full_hz);
    if (s.whine_full_hz <= s.whine_fade_in_hz) t->fail("full_hz", "must be greater than fade_in_hz");
    t->finish();
  }
  root.finish();
  return s;
}

SoundSettings load_sound_settings(const std::filesystem::path& file) { return parse_sound_settings(read_toml_file(file)); }

SoundBankDef parse_sound_bank(const TomlDocument& doc) {
  const ConfigTable root = ConfigTable::root(doc);
  SoundBankDef b;
  for (const ConfigTable& t : root.tables("engine_loop")) {
    b.engine_loops.push_back({t.real("rpm", Range::positive()), t.path("file")});
    t.finish();
  }
  if (b.engine_loops.empty()) root.fail("engine_loop", "at least one [[engine_loop]] is needed");
  std::sort(b.engine_loops.begin(), b.engine_loops.end(),
            [](const EngineLoopDef& a, const EngineLoopDef& c) { return a.rpm < c.rpm; });
  for (std::size_t i = 1; i < b.engine_loops.size(); ++i)
    if (b.engine_loops[i].rpm == b.engine_loops[i - 1].rpm) root.fail("engine_loop", "two loops at the same rpm");
  b.starter = root.path("starter");
  b.stall = root.path("stall");
  b.squeal = root.path("squeal");
  b.wind = root.path("wind");
  b.impact = root.path("impact");
  {
    const ConfigTable w = root.table("whine");
    b.whine = w.path("file");
    b.whine_base_hz = w.real("base_hz", Range::between(20.0, 5000.0));
    w.finish();
  }
  for (const ConfigTable& t : root.tables("rolling")) {
    b.rolling.emplace_back(t.string("name"), t.path("file"));
    t.finish();
  }
  if (const auto surfaces = root.table_if("surface")) {
    for (const auto& [key, node] : surfaces->raw()) {
      const std::string name(key.str());
      const ConfigTable t = surfaces->table(name);
      SurfaceSoundDef d;
      d.rolling = t.string("rolling", "");
      if (!d.rolling.empty()) {
        const bool known = std::any_of(b.rolling.begin(), b.rolling.end(),
                                       [&](const auto& r) { return r.first == d.rolling; });
        if (!known) t.fail("rolling", "no [[rolling]] sound is named '" + d.rolling + "'");
      }
      d.rolling_gain = t.real("rolling_gain", Range::between(0.0, 4.0), d.rolling_gain);
      d.rolling_pitch = t.real("rolling_pitch", Range::between(0.1, 4.0), d.rolling_pitch);
      d.squeal = t.real("squeal", Range::between(0.0, 2.0), d.squeal);
      t.finish();
      b.surfaces[name] = d;
    }
  }
  root.finish();
  return b;
}

SoundBankDef load_sound_bank(const std::filesystem::path& sounds_dir) {
  return parse_sound_bank(read_toml_file(sounds_dir / "sounds.toml"));
}

}  // namespace cabsim::sound
