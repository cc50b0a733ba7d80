#include "sim/terrain/import_crg.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <sstream>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"
#include "sim/terrain/text_fields.hpp"

namespace cabsim::terrain {

namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}
std::optional<double> to_number(std::string s) {
  s = trim(s);
  double v = 0.0;
  const char* b = s.data();
  if (!s.empty() && s[0] == '+') ++b;
  auto [end, ec] = std::from_chars(b, s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class Role { Phi, Slope, Banking, Section };

struct Channel {
  Role role;
  std::optional<double> v;  // from "long section at v = X"
  int line;
};

struct Header {
  std::map<std::string, std::pair<double, int>> road;  // $ROAD_CRG key -> value, line
  std::vector<Channel> channels;
  std::string format;
  int format_line = 0;
  bool u_virtual = false;
  std::size_t data_offset = 0;  // byte offset of the data section
  int data_line = 0;            // line number of the first data line
};

const char* const kRoadKeys[] = {
    "reference_line_start_u", "reference_line_end_u", "reference_line_increment", "long_section_v_right",
    "long_section_v_left", "long_section_v_increment", "reference_line_start_x", "reference_line_start_y",
    "reference_line_end_x", "reference_line_end_y", "reference_line_start_phi", "reference_line_end_phi",
    "reference_line_start_z", "reference_line_end_z", "reference_line_start_s", "reference_line_end_s",
    "reference_line_start_b", "reference_line_end_b", "reference_line_offset_x", "reference_line_offset_y",
    "reference_line_offset_phi", "reference_line_offset_z"};

class HeaderReader {
public:
  HeaderReader(const std::string& bytes, std::string file) : bytes_(bytes), file_(std::move(file)) {}

  Header read() {
    std::string block;
    std::size_t pos = 0;
    int line = 0;
    while (pos < bytes_.size()) {
      std::size_t end = bytes_.find('\n', pos);
      if (end == std::string::npos) end = bytes_.size();
      const std::string raw = bytes_.substr(pos, end - pos);
      if (end == bytes_.size()) fail(line + 1, "file ends before the data section (no $$$$... separator line): truncated?");
      pos = end + 1;
      ++line;
      const std::string s = trim(raw);
      if (s.rfind("$$$$", 0) == 0) {  // the separator line before the data
        h_.data_offset = std::min(pos, bytes_.size());
        h_.data_line = line + 1;
        finish(line);
        return h_;
      }
      if (s.empty() || s[0] == '*' || s.rfind("$!", 0) == 0) continue;
      if (s[0] == '$') {
        block = lower(trim(s.substr(1, s.find('!') == std::string::npos ? std::string::npos : s.find('!') - 1)));
        if (block == "road_crg_mods" || block == "road_crg_file" || block == "road_crg_file_i")
          fail(line, "$" + block + " is not supported (modifiers and include files); allowed blocks: $CT, $ROAD_CRG, "
                         "$ROAD_CRG_OPTS, $KD_Definition");
        continue;
      }
      if (block == "road_crg") road_line(s, line);
      else if (block == "kd_definition") channel_line(s, line);
      // $CT text and $ROAD_CRG_OPTS (evaluation options) do not change the road.
    }
    fail(line, "file ends before the data section (no $$$$... separator line): truncated?");
  }

  [[noreturn]] void fail(int line, const std::string& what) const { throw InputError(file_, line, 0, what); }

private:
  void road_line(const std::string& s, int line) {
    const std::string body = trim(s.substr(0, s.find('!')));
    const auto eq = body.find('=');
    if (eq == std::string::npos) fail(line, "$ROAD_CRG line " + quoted_text(s) + " is not KEY = value");
    const std::string key = lower(trim(body.substr(0, eq)));
    if (std::find(std::begin(kRoadKeys), std::end(kRoadKeys), key) == std::end(kRoadKeys))
      fail(line, "unknown $ROAD_CRG key " + key);
    const auto v = to_number(body.substr(eq + 1));
    if (!v) fail(line, key + ": bad number " + quoted_text(trim(body.substr(eq + 1))));
    h_.road[key] = {*v, line};
  }

  void channel_line(const std::string& s, int line) {
    const std::string body = trim(s.substr(0, s.find('!')));
    if (body.rfind("#:", 0) == 0) {
      h_.format = body.substr(2, 4);
      h_.format_line = line;
      if (h_.format != "LRFI" && h_.format != "LDFI" && h_.format != "KRBI" && h_.format != "KDBI")
        fail(line, "data format " + h_.format + " is not supported; allowed: LRFI, LDFI, KRBI, KDBI");
      return;
    }
    if (body.size() < 2 || body[1] != ':') fail(line, "$KD_Definition line " + quoted_text(s) + " is not #:FORMAT, U:... or D:...");
    std::vector<std::string> parts;
    std::stringstream ss(body.substr(2));
    for (std::string p; std::getline(ss, p, ',');) parts.push_back(trim(p));
    const std::string name = parts.empty() ? "" : lower(parts[0]);
    if (body[0] == 'U') {
      if (parts.size() != 4) fail(line, "the U channel must be virtual (name,unit,start,increment); a u data column is not supported");
      h_.u_virtual = true;
      return;
    }
    if (body[0] != 'D') fail(line, "unknown channel kind '" + printable(std::string(1, body[0])) + "'; allowed: U, D");
    const std::string unit = parts.size() > 1 ? lower(parts[1]) : "";
    const auto need_unit = [&](const char* u) {
      if (unit != u) fail(line, "channel " + name + " unit '" + printable(unit) + "'; allowed: " + u);
    };
    if (name == "reference line phi") need_unit("rad"), h_.channels.push_back({Role::Phi, {}, line});
    else if (name == "reference line slope") need_unit("m/m"), h_.channels.push_back({Role::Slope, {}, line});
    else if (name == "reference line banking") need_unit("m/m"), h_.channels.push_back({Role::Banking, {}, line});
    else if (name.rfind("long section", 0) == 0) {
      need_unit("m");
      std::optional<double> v;
      if (const auto eq = name.find('='); name.find("at v") != std::string::npos && eq != std::string::npos) {
        v = to_number(name.substr(eq + 1));
        if (!v) fail(line, "long section position " + quoted_text(name.substr(eq + 1)) + " is not a number");
      }
      h_.channels.push_back({Role::Section, v, line});
    } else {
      fail(line, "channel " + quoted_text(name) + " is not supported; allowed: reference line phi, reference line slope, "
                 "reference line banking, long section ...");
    }
  }

  void finish(int line) {
    if (h_.format.empty()) fail(line, "$KD_Definition has no #:FORMAT line before the data");
    if (!h_.u_virtual) fail(line, "$KD_Definition has no virtual U channel (u start and increment)");
    for (const char* k : {"reference_line_start_u", "reference_line_end_u", "reference_line_increment"})
      if (!h_.road.count(k)) fail(line, std::string("$ROAD_CRG needs ") + k);
  }

  const std::string& bytes_;
  std::string file_;
  Header h_;
};

double key_or(const Header& h, const std::string& key, double fallback) {
  auto it = h.road.find(key);
  return it == h.road.end() ? fallback : it->second.first;
}

// Lays out the long-section positions from the header (increment) or from the channel names.
std::vector<double> section_positions(const Header& h, const HeaderReader& r) {
  std::vector<const Channel*> sections;
  for (const Channel& c : h.channels)
    if (c.role == Role::Section) sections.push_back(&c);
  if (sections.empty()) r.fail(h.data_line - 1, "$KD_Definition defines no long section");
  std::vector<double> v;
  if (h.road.count("long_section_v_increment")) {
    const double right = key_or(h, "long_section_v_right", kNaN), left = key_or(h, "long_section_v_left", kNaN);
    const double inc = h.road.at("long_section_v_increment").first;
    const int at = h.road.at("long_section_v_increment").second;
    if (!std::isfinite(right) || !std::isfinite(left) || !(inc > 0.0) || left <= right)
      r.fail(at, "long_section_v_right < long_section_v_left and long_section_v_increment > 0 are needed");
    const double n = (left - right) / inc;
    if (std::abs(n - std::round(n)) > 1e-6 || static_cast<std::size_t>(std::lround(n)) + 1 != sections.size())
      r.fail(at, "long sections from v_right to v_left by the increment are " + std::to_string(n + 1) + ", $KD_Definition has " +
                     std::to_string(sections.size()));
    for (std::size_t i = 0; i < sections.size(); ++i) v.push_back(right + static_cast<double>(i) * inc);
    return v;
  }
  for (const Channel* c : sections) {
    if (!c->v) r.fail(c->line, "long section has no position (\"long section at v = X\") and no long_section_v_increment is given");
    if (!v.empty() && *c->v <= v.back()) r.fail(c->line, "long section positions must increase from right to left");
    v.push_back(*c->v);
  }
  return v;
}

// Reads the data records: nu records of `nd` values each. NaN marks a missing value.
std::vector<double> read_records(const std::string& bytes, const Header& h, int nu, const std::string& file) {
  const std::size_t nd = h.channels.size(), want = static_cast<std::size_t>(nu) * nd;
  // A header's counts are only a claim: a few lines may ask for a 240 GB reservation. 2^28
  // values (2 GiB read, a 1 GiB grid) is far past real roads; the file's size bounds the rest.
  constexpr std::size_t kMaxValues = std::size_t{1} << 28;
  if (want > kMaxValues)
    throw InputError(file, h.data_line, 0, "the header asks for " + std::to_string(want) + " values (" + std::to_string(nu) +
                                               " u samples x " + std::to_string(nd) + " channels), more than the limit of " +
                                               std::to_string(kMaxValues));
  std::vector<double> data;
  data.reserve(std::min(want, bytes.size() / 4 + 1));
  if (h.format[0] == 'K') {  // binary, big-endian IEEE
    const std::size_t size = h.format == "KRBI" ? 4 : 8;
    const std::size_t have = (bytes.size() - h.data_offset) / size;
    if (have < want)
      throw InputError(file, h.data_line, 0, "binary data holds " + std::to_string(have) + " values, the header needs " +
                                                 std::to_string(want) + " (" + std::to_string(nu) + " u samples x " +
                                                 std::to_string(nd) + " channels): truncated or wrong count");
    if (bytes.size() - h.data_offset - want * size >= 80)
      throw InputError(file, h.data_line, 0, "binary data holds " + std::to_string(have) + " values, more than one 80-byte record beyond the " +
                                                 std::to_string(want) + " the header needs: wrong count");
    const auto* p = reinterpret_cast<const unsigned char*>(bytes.data() + h.data_offset);
    for (std::size_t i = 0; i < want; ++i, p += size) {
      std::uint64_t bits = 0;
      for (std::size_t k = 0; k < size; ++k) bits = (bits << 8) | p[k];
      if (size == 4) {
        const auto b32 = static_cast<std::uint32_t>(bits);
        float f;
        std::memcpy(&f, &b32, 4);
        data.push_back(f);
      } else {
        double d;
        std::memcpy(&d, &bits, 8);
        data.push_back(d);
      }
    }
    return data;
  }
  // Text: every record starts on a new line; fields of fixed width, 80 characters a line.
  const std::size_t width = h.format == "LRFI" ? 10 : 20;
  std::size_t pos = h.data_offset;
  int line = h.data_line;
  std::size_t in_record = 0;
  while (pos < bytes.size()) {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) end = bytes.size();
    std::string text = bytes.substr(pos, end - pos);
    if (!text.empty() && text.back() == '\r') text.pop_back();
    pos = end + 1;
    if (trim(text).empty()) {
      ++line;
      continue;
    }
    if (data.size() >= want) throw InputError(file, line, 0, "more data than the header's " + std::to_string(want) + " values: wrong count");
    for (std::size_t col = 0; col < text.size() && in_record < nd; col += width, ++in_record) {
      const std::string field = text.substr(col, width);
      if (field.find('*') != std::string::npos) {  // *missing* and **unused**
        data.push_back(kNaN);
        continue;
      }
      const auto v = to_number(field);
      if (!v) throw InputError(file, line, static_cast<int>(col) + 1, "bad number " + quoted_text(trim(field)));
      data.push_back(*v);
    }
    if (in_record == nd) in_record = 0;
    ++line;
  }
  if (data.size() != want)
    throw InputError(file, line, 0, "data holds " + std::to_string(data.size()) + " values, the header needs " + std::to_string(want) +
                                        " (" + std::to_string(nu) + " u samples x " + std::to_string(nd) + " channels): truncated or wrong count");
  return data;
}

// Missing grid values: linear between the nearest valid values across v, the nearest one at
// the road's edges; a row with none takes the previous row (OpenCRG's tools fill similarly).
int fill_missing(std::vector<float>& grid, int nu, int nv, const std::string& file) {
  int filled = 0;
  for (int i = 0; i < nu; ++i) {
    float* row = &grid[static_cast<std::size_t>(i) * nv];
    std::vector<int> valid;
    for (int j = 0; j < nv; ++j)
      if (std::isfinite(row[j])) valid.push_back(j);
    if (valid.empty()) {
      if (i == 0) throw InputError(file, 0, 0, "the first u sample has no valid height in any long section");
      std::copy(row - nv, row, row);
      filled += nv;
      continue;
    }
    for (int j = 0; j < nv; ++j) {
      if (std::isfinite(row[j])) continue;
      auto hi = std::lower_bound(valid.begin(), valid.end(), j);
      if (hi == valid.end()) row[j] = row[valid.back()];
      else if (hi == valid.begin()) row[j] = row[*hi];
      else {
        const int a = *(hi - 1), b = *hi;
        row[j] = row[a] + (row[b] - row[a]) * static_cast<float>(j - a) / static_cast<float>(b - a);
      }
      ++filled;
    }
  }
  return filled;
}

void build_reference_line(CrgRoad& road, const Header& h, const std::vector<double>& data, const HeaderReader& r) {
  const int nu = road.nu;
  const std::size_t nd = h.channels.size();
  const auto channel = [&](Role role) -> int {
    for (std::size_t c = 0; c < nd; ++c)
      if (h.channels[c].role == role) return static_cast<int>(c);
    return -1;
  };
  const auto ramp = [&](const char* start, const char* end, int i) {
    const double a = key_or(h, start, 0.0), b = key_or(h, end, a);
    return nu > 1 ? a + (b - a) * i / (nu - 1) : a;
  };
  const int cp = channel(Role::Phi), cs = channel(Role::Slope), cb = channel(Role::Banking);
  road.phi_rad.resize(static_cast<std::size_t>(nu));
  road.slope.resize(static_cast<std::size_t>(nu));
  road.banking.resize(static_cast<std::size_t>(nu));
  for (int i = 0; i < nu; ++i) {
    const double* rec = &data[static_cast<std::size_t>(i) * nd];
    // Without a channel the heading, slope and banking run linearly from start to end value.
    road.phi_rad[i] = cp >= 0 ? rec[cp] : ramp("reference_line_start_phi", "reference_line_end_phi", i);
    road.slope[i] = cs >= 0 ? rec[cs] : ramp("reference_line_start_s", "reference_line_end_s", i);
    road.banking[i] = cb >= 0 ? rec[cb] : ramp("reference_line_start_b", "reference_line_end_b", i);
    if (i > 0 && (!std::isfinite(road.phi_rad[i]) || !std::isfinite(road.slope[i])))
      r.fail(h.data_line, "reference line heading or slope is missing at u sample " + std::to_string(i));
    if (!std::isfinite(road.banking[i])) road.banking[i] = i > 0 ? road.banking[i - 1] : 0.0;
  }
  if (nu > 1) {  // interval values: index 0 is unused in the file
    road.phi_rad[0] = road.phi_rad[1];
    road.slope[0] = road.slope[1];
  }
  road.offset_x_m = key_or(h, "reference_line_offset_x", 0.0);
  road.offset_y_m = key_or(h, "reference_line_offset_y", 0.0);
  road.offset_z_m = key_or(h, "reference_line_offset_z", 0.0);
  road.offset_phi_rad = key_or(h, "reference_line_offset_phi", 0.0);
  // Local reference line, then the map offset: rotate by offset_phi about the origin, shift.
  double x = key_or(h, "reference_line_start_x", 0.0), y = key_or(h, "reference_line_start_y", 0.0);
  double z = key_or(h, "reference_line_start_z", 0.0);
  const double c = std::cos(road.offset_phi_rad), s = std::sin(road.offset_phi_rad);
  for (int i = 0; i < nu; ++i) {
    if (i > 0) {
      x += road.u_increment_m * std::cos(road.phi_rad[i]);
      y += road.u_increment_m * std::sin(road.phi_rad[i]);
      z += road.u_increment_m * road.slope[i];
    }
    road.x_m.push_back(c * x - s * y + road.offset_x_m);
    road.y_m.push_back(s * x + c * y + road.offset_y_m);
    road.z_m.push_back(z + road.offset_z_m);
  }
  for (double& p : road.phi_rad) p += road.offset_phi_rad;
}

}  // namespace

CrgRoad load_crg(const std::filesystem::path& path) {
  const std::string bytes = read_input_file(path, 1024 * kMiB, "OpenCRG file");
  HeaderReader reader(bytes, path.string());
  const Header h = reader.read();
  CrgRoad road;
  road.file = path.string();
  road.data_format = h.format;
  road.u_start_m = h.road.at("reference_line_start_u").first;
  road.u_end_m = h.road.at("reference_line_end_u").first;
  road.u_increment_m = h.road.at("reference_line_increment").first;
  const int inc_line = h.road.at("reference_line_increment").second;
  const double n = (road.u_end_m - road.u_start_m) / road.u_increment_m;
  if (!(road.u_increment_m > 0.0) || !(n >= 1.0) || n > 1e8 || std::abs(n - std::round(n)) > 1e-6 * std::max(1.0, n))
    reader.fail(inc_line, "reference_line_end_u - start_u must be a whole positive number of reference_line_increment");
  road.nu = static_cast<int>(std::lround(n)) + 1;
  road.v_m = section_positions(h, reader);
  const std::vector<double> data = read_records(bytes, h, road.nu, road.file);
  build_reference_line(road, h, data, reader);
  road.grid_m.resize(static_cast<std::size_t>(road.nu) * road.v_m.size());
  std::size_t next = 0;
  for (int i = 0; i < road.nu; ++i)
    for (std::size_t c = 0; c < h.channels.size(); ++c)
      if (h.channels[c].role == Role::Section)
        road.grid_m[next++] = static_cast<float>(data[static_cast<std::size_t>(i) * h.channels.size() + c]);
  road.missing_filled = fill_missing(road.grid_m, road.nu, road.nv(), road.file);
  return road;
}

double CrgRoad::interval(double u, int& i) const {
  const double g = std::clamp((u - u_start_m) / u_increment_m, 0.0, static_cast<double>(nu - 1));
  i = std::min(static_cast<int>(g), nu - 2);
  return g - i;
}

double CrgRoad::height_uv(double u, double v) const {
  int i = 0;
  const double fu = interval(u, i);
  const double vc = std::clamp(v, v_m.front(), v_m.back());
  int j = static_cast<int>(std::upper_bound(v_m.begin(), v_m.end(), vc) - v_m.begin()) - 1;
  j = std::clamp(j, 0, nv() - 2);
  const double fv = nv() > 1 ? (vc - v_m[j]) / (v_m[j + 1] - v_m[j]) : 0.0;
  const auto g = [&](int a, int b) { return static_cast<double>(grid_m[static_cast<std::size_t>(a) * nv() + b]); };
  const int j1 = nv() > 1 ? j + 1 : j;
  const double grid = (1 - fu) * ((1 - fv) * g(i, j) + fv * g(i, j1)) + fu * ((1 - fv) * g(i + 1, j) + fv * g(i + 1, j1));
  const double zr = (1 - fu) * z_m[i] + fu * z_m[i + 1];
  const double b = (1 - fu) * banking[i] + fu * banking[i + 1];
  return grid + zr + b * vc;
}

double CrgRoad::heading_at(double u) const {
  int i = 0;
  interval(u, i);
  return phi_rad[static_cast<std::size_t>(i) + 1];
}

void CrgRoad::world_xy(double u, double v, double& x, double& y) const {
  int i = 0;
  const double fu = interval(u, i);
  const double h = phi_rad[static_cast<std::size_t>(i) + 1];
  // The lateral direction at a sample bisects the headings of the intervals on either side,
  // so neighbouring cells share their edge and the mesh has no gaps on curves.
  const auto normal_at = [&](int k) {
    const double a = phi_rad[static_cast<std::size_t>(k)], b = phi_rad[static_cast<std::size_t>(std::min(k + 1, nu - 1))];
    const double mid = k == 0 ? b : std::atan2(std::sin(a) + std::sin(b), std::cos(a) + std::cos(b));
    return std::array<double, 2>{-std::sin(mid), std::cos(mid)};
  };
  const auto n0 = normal_at(i), n1 = normal_at(i + 1);
  x = x_m[i] + fu * (x_m[i + 1] - x_m[i]) + v * ((1 - fu) * n0[0] + fu * n1[0]);
  y = y_m[i] + fu * (y_m[i + 1] - y_m[i]) + v * ((1 - fu) * n0[1] + fu * n1[1]);
  (void)h;
}

SurfaceMesh crg_mesh(const CrgRoad& road, const std::string& surface) {
  SurfaceMesh mesh;
  mesh.source = road.file;
  const int nv = road.nv();
  for (int i = 0; i < road.nu; ++i) {
    const double u = road.u_start_m + i * road.u_increment_m;
    for (int j = 0; j < nv; ++j) {
      double x = 0, y = 0;
      road.world_xy(u, road.v_m[static_cast<std::size_t>(j)], x, y);
      mesh.vertices.push_back({x, y, road.height_uv(u, road.v_m[static_cast<std::size_t>(j)])});
    }
  }
  if (nv < 2) throw InputError(road.file, 0, 0, "a road surface needs at least two long sections");
  for (int i = 0; i + 1 < road.nu; ++i)
    for (int j = 0; j + 1 < nv; ++j) {
      const auto a = static_cast<std::uint32_t>(i * nv + j), b = a + 1, c = a + static_cast<std::uint32_t>(nv), d = c + 1;
      mesh.add_triangle(a, c, b, surface, 1.0f);
      mesh.add_triangle(b, c, d, surface, 1.0f);
    }
  return mesh;
}

}  // namespace cabsim::terrain
