#include "sim/terrain/import_rdf.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"
#include "sim/terrain/text_fields.hpp"

namespace cabsim::terrain {

namespace {

struct Value {
  std::string text;  // unquoted
  bool quoted = false;
  int line = 0;
};

struct Table {
  std::string name;  // "XZ_DATA" for (XZ_DATA), else the joined column header
  std::vector<std::string> columns;
  int line = 0;
  std::vector<std::vector<double>> rows;
  std::vector<int> row_lines;
};

struct Section {
  int line = 0;
  std::map<std::string, Value> keys;
  std::vector<Table> tables;
};

struct RdfText {
  std::string file;
  std::map<std::string, Section> sections;

  [[noreturn]] void fail(int line, const std::string& what, int column = 0) const {
    throw InputError(file, line, column, what);
  }
  const Section* section(const std::string& name) const {
    auto it = sections.find(name);
    return it == sections.end() ? nullptr : &it->second;
  }
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// `$` starts a comment outside quotes; a line starting with `!` is a comment.
std::string strip_comment(const std::string& line) {
  if (!line.empty() && line[0] == '!') return "";
  bool in_quote = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    if (line[i] == '\'') in_quote = !in_quote;
    if (line[i] == '$' && !in_quote) return line.substr(0, i);
  }
  return line;
}

std::optional<double> to_number(const std::string& s) {
  double v = 0.0;
  const char* b = s.data();
  if (!s.empty() && s[0] == '+') ++b;
  auto [end, ec] = std::from_chars(b, s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v)) return std::nullopt;
  return v;
}

RdfText parse(const std::filesystem::path& path) {
  std::istringstream in(read_input_file(path, 256 * kMiB, "road data file"));
  RdfText rdf{path.string(), {}};
  Section* section = nullptr;
  std::string raw;
  int line = 0;
  while (std::getline(in, raw)) {
    ++line;
    const std::string s = trim(strip_comment(raw));
    if (s.empty()) continue;
    if (s.front() == '[') {
      if (s.back() != ']') rdf.fail(line, "section header " + quoted_text(s) + " has no closing ']'");
      const std::string name = upper(trim(s.substr(1, s.size() - 2)));
      if (rdf.sections.count(name)) rdf.fail(line, "section [" + printable(name) + "] appears twice");
      section = &rdf.sections[name];
      section->line = line;
      continue;
    }
    if (!section) rdf.fail(line, quoted_text(s) + " before the first [SECTION]");
    if (s.front() == '{' || s.front() == '(') {
      const char close = s.front() == '{' ? '}' : ')';
      if (s.back() != close) rdf.fail(line, "table header " + quoted_text(s) + " has no closing '" + close + "'");
      Table t;
      t.line = line;
      std::istringstream cols(s.substr(1, s.size() - 2));
      for (std::string c; cols >> c;) t.columns.push_back(upper(c));
      t.name = s.front() == '(' ? (t.columns.empty() ? "" : t.columns[0]) : "{}";
      section->tables.push_back(std::move(t));
      continue;
    }
    if (const auto eq = s.find('='); eq != std::string::npos) {
      const std::string key = upper(trim(s.substr(0, eq)));
      std::string v = trim(s.substr(eq + 1));
      Value value{v, false, line};
      if (!v.empty() && v.front() == '\'') {
        if (v.size() < 2 || v.back() != '\'') rdf.fail(line, printable(key) + ": string value has no closing quote");
        value.text = v.substr(1, v.size() - 2);
        value.quoted = true;
      }
      if (key.empty()) rdf.fail(line, "'=' with no key");
      section->keys[key] = value;
      continue;
    }
    if (s.front() == '\'') continue;  // a string row, as in (COMMENTS) {comment_string}
    if (section->tables.empty()) rdf.fail(line, "data row " + quoted_text(s) + " outside a table (no { header } or (BLOCK) before it)");
    Table& t = section->tables.back();
    std::vector<double> row;
    const std::size_t row_at = raw.find(s);  // where the row's text starts, for the column
    constexpr const char* kBlank = " \t\r\v\f";
    for (std::size_t at = s.find_first_not_of(kBlank); at != std::string::npos; at = s.find_first_not_of(kBlank, at)) {
      const std::size_t end = std::min(s.find_first_of(kBlank, at), s.size());
      const std::string f = s.substr(at, end - at);
      const auto v = to_number(f);
      if (!v) rdf.fail(line, "bad number " + quoted_text(f) + " in a data row", static_cast<int>(row_at + at) + 1);
      row.push_back(*v);
      at = end;
    }
    t.rows.push_back(std::move(row));
    t.row_lines.push_back(line);
  }
  if (in.bad()) rdf.fail(line, "read error");
  return rdf;
}

// --- units ---------------------------------------------------------------------------------

struct Units {
  double length_m = 1.0;
  double angle_rad = M_PI / 180.0;  // Adams' default angle unit is the degree
};

double unit_factor(const RdfText& rdf, const Section& units, const std::string& key,
                   const std::map<std::string, double>& allowed, double fallback) {
  auto it = units.keys.find(key);
  if (it == units.keys.end()) return fallback;
  const std::string v = [&] {
    std::string l = it->second.text;
    for (char& c : l) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return l;
  }();
  auto found = allowed.find(v);
  if (found == allowed.end()) {
    std::string names;
    for (const auto& [n, f] : allowed) names += (names.empty() ? "" : ", ") + n;
    rdf.fail(it->second.line, "unknown " + key + " unit '" + printable(it->second.text) + "'; allowed: " + names);
  }
  return found->second;
}

Units read_units(const RdfText& rdf) {
  Units u;
  const Section* s = rdf.section("UNITS");
  if (!s) return u;  // no [UNITS]: metre and degree, the units of the Adams road examples
  static const std::map<std::string, double> length{{"mm", 1e-3}, {"millimeter", 1e-3}, {"cm", 1e-2}, {"centimeter", 1e-2},
                                                    {"meter", 1.0}, {"m", 1.0}, {"km", 1e3}, {"kilometer", 1e3},
                                                    {"inch", 0.0254}, {"in", 0.0254}, {"foot", 0.3048}, {"ft", 0.3048},
                                                    {"mile", 1609.344}};
  static const std::map<std::string, double> angle{{"degree", M_PI / 180.0}, {"deg", M_PI / 180.0}, {"radian", 1.0}, {"rad", 1.0}};
  // Force, mass and time do not enter a road's geometry, but a unit outside Adams' list means
  // the file is not what we think it is.
  static const std::map<std::string, double> force{{"newton", 1}, {"n", 1}, {"knewton", 1}, {"kn", 1}, {"millinewton", 1},
                                                   {"dyne", 1}, {"pound_force", 1}, {"kpound_force", 1}, {"kg_force", 1},
                                                   {"ounce_force", 1}, {"centinewton", 1}};
  static const std::map<std::string, double> mass{{"kg", 1}, {"kilogram", 1}, {"gram", 1}, {"g", 1}, {"megagram", 1},
                                                  {"pound_mass", 1}, {"kpound_mass", 1}, {"slug", 1}, {"ounce_mass", 1}};
  static const std::map<std::string, double> time{{"second", 1}, {"sec", 1}, {"s", 1}, {"millisecond", 1}, {"ms", 1},
                                                  {"microsecond", 1}, {"minute", 1}, {"min", 1}, {"hour", 1}};
  u.length_m = unit_factor(rdf, *s, "LENGTH", length, 1.0);
  u.angle_rad = unit_factor(rdf, *s, "ANGLE", angle, M_PI / 180.0);
  unit_factor(rdf, *s, "FORCE", force, 1.0);
  unit_factor(rdf, *s, "MASS", mass, 1.0);
  unit_factor(rdf, *s, "TIME", time, 1.0);
  for (const auto& [key, value] : s->keys)
    if (key != "LENGTH" && key != "ANGLE" && key != "FORCE" && key != "MASS" && key != "TIME")
      rdf.fail(value.line, "unknown key " + printable(key) + " in [UNITS]; allowed: LENGTH, FORCE, ANGLE, MASS, TIME");
  return u;
}

double number_key(const RdfText& rdf, const Section* s, const std::string& key, double fallback, double lo, double hi) {
  if (!s) return fallback;
  auto it = s->keys.find(key);
  if (it == s->keys.end()) return fallback;
  const auto v = to_number(it->second.text);
  if (!v) rdf.fail(it->second.line, key + ": bad number " + quoted_text(it->second.text));
  if (*v < lo || *v > hi)
    rdf.fail(it->second.line, key + " = " + quoted_text(it->second.text) + " is out of range " + std::to_string(lo) + " .. " + std::to_string(hi));
  return *v;
}

std::string string_key(const RdfText& rdf, const Section* s, const std::string& key, const std::string& fallback) {
  if (!s) return fallback;
  auto it = s->keys.find(key);
  if (it == s->keys.end()) return fallback;
  (void)rdf;
  return upper(it->second.text);
}

struct Placement {
  double offset_m = 0.0, rotation_rad = 0.0, mu = 1.0;
  void apply(std::array<double, 3>& p) const {
    const double c = std::cos(rotation_rad), s = std::sin(rotation_rad);
    p = {c * p[0] - s * p[1], s * p[0] + c * p[1], p[2] + offset_m};
  }
};

const Table& only_table(const RdfText& rdf, const Section& s, const std::string& section, std::size_t columns) {
  if (s.tables.size() != 1) rdf.fail(s.line, "[" + section + "] needs exactly one { ... } table, has " + std::to_string(s.tables.size()));
  const Table& t = s.tables[0];
  if (t.columns.size() != columns)
    rdf.fail(t.line, "[" + section + "] table needs " + std::to_string(columns) + " columns, header names " + std::to_string(t.columns.size()));
  for (std::size_t r = 0; r < t.rows.size(); ++r)
    if (t.rows[r].size() != columns)
      rdf.fail(t.row_lines[r], "row has " + std::to_string(t.rows[r].size()) + " numbers, the table has " + std::to_string(columns) + " columns");
  return t;
}

void check_count(const RdfText& rdf, const Section& s, const std::string& section, const std::string& key, std::size_t rows) {
  auto it = s.keys.find(key);
  if (it == s.keys.end()) rdf.fail(s.line, "[" + section + "] needs " + key);
  const auto v = to_number(it->second.text);
  if (!v || *v < 0 || *v != std::floor(*v)) rdf.fail(it->second.line, key + ": bad count " + quoted_text(it->second.text));
  if (static_cast<std::size_t>(*v) != rows)
    rdf.fail(it->second.line, key + " = " + printable(it->second.text) + " but the table has " + std::to_string(rows) + " rows (wrong count or truncated file)");
}

SurfaceMesh load_3d(const RdfText& rdf, const Units& u, const Placement& place, const RdfOptions& o) {
  const Section* nodes = rdf.section("NODES");
  const Section* elements = rdf.section("ELEMENTS");
  if (!nodes || !elements) rdf.fail(0, "a METHOD '3D' road needs [NODES] and [ELEMENTS]");
  const Table& nt = only_table(rdf, *nodes, "NODES", 4);
  const Table& et = only_table(rdf, *elements, "ELEMENTS", 4);
  check_count(rdf, *nodes, "NODES", "NUMBER_OF_NODES", nt.rows.size());
  check_count(rdf, *elements, "ELEMENTS", "NUMBER_OF_ELEMENTS", et.rows.size());
  SurfaceMesh mesh;
  mesh.source = rdf.file;
  std::map<long long, std::uint32_t> index_of;
  for (std::size_t r = 0; r < nt.rows.size(); ++r) {
    const auto& row = nt.rows[r];
    const auto id = static_cast<long long>(row[0]);
    if (row[0] != std::floor(row[0]) || !index_of.emplace(id, static_cast<std::uint32_t>(r)).second)
      rdf.fail(nt.row_lines[r], "node number " + std::to_string(row[0]) + " is not a whole number or appears twice");
    std::array<double, 3> p{row[1] * u.length_m, row[2] * u.length_m, row[3] * u.length_m};
    place.apply(p);
    mesh.vertices.push_back(p);
  }
  for (std::size_t r = 0; r < et.rows.size(); ++r) {
    const auto& row = et.rows[r];
    std::uint32_t v[3];
    for (int k = 0; k < 3; ++k) {
      auto it = index_of.find(static_cast<long long>(row[static_cast<std::size_t>(k)]));
      if (it == index_of.end() || row[static_cast<std::size_t>(k)] != std::floor(row[static_cast<std::size_t>(k)]))
        rdf.fail(et.row_lines[r], "element names node " + std::to_string(row[static_cast<std::size_t>(k)]) + ", which [NODES] does not define");
      v[k] = it->second;
    }
    const double mu = row[3] * place.mu;
    if (!(mu >= 0.0 && mu <= 10.0)) rdf.fail(et.row_lines[r], "element mu " + std::to_string(mu) + " is out of range 0 .. 10");
    mesh.add_triangle(v[0], v[1], v[2], o.surface, static_cast<float>(mu));
  }
  if (mesh.triangles.empty()) rdf.fail(elements->line, "[ELEMENTS] has no elements");
  return mesh;
}

SurfaceMesh load_2d(const RdfText& rdf, const Units& u, const Placement& place, const RdfOptions& o) {
  const Section* model = rdf.section("MODEL");
  const std::string type = string_key(rdf, model, "ROAD_TYPE", "");
  if (type != "POLY_LINE")
    rdf.fail(model->keys.count("ROAD_TYPE") ? model->keys.at("ROAD_TYPE").line : model->line,
             "2D ROAD_TYPE '" + printable(type) + "' is not supported; supported: 'poly_line'");
  if (!(o.width_2d_m > 0.0)) throw InputError(rdf.file, 0, 0, "2D road width must be > 0");
  const Table* xz = nullptr;
  for (const auto& [name, s] : rdf.sections)
    for (const Table& t : s.tables)
      if (t.name == "XZ_DATA") xz = &t;
  if (!xz) rdf.fail(model->line, "a 2D poly_line road needs an (XZ_DATA) block");
  if (xz->rows.size() < 2) rdf.fail(xz->line, "(XZ_DATA) needs at least two rows, has " + std::to_string(xz->rows.size()));
  SurfaceMesh mesh;
  mesh.source = rdf.file;
  double last_x = -1e300;
  for (std::size_t r = 0; r < xz->rows.size(); ++r) {
    const auto& row = xz->rows[r];
    if (row.size() != 3) rdf.fail(xz->row_lines[r], "(XZ_DATA) row needs 3 numbers (x z_left z_right), has " + std::to_string(row.size()));
    const double x = row[0] * u.length_m;
    if (x <= last_x) rdf.fail(xz->row_lines[r], "(XZ_DATA) x must increase from row to row");
    last_x = x;
    std::array<double, 3> right{x, -0.5 * o.width_2d_m, row[2] * u.length_m}, left{x, 0.5 * o.width_2d_m, row[1] * u.length_m};
    place.apply(right);
    place.apply(left);
    mesh.vertices.push_back(right);
    mesh.vertices.push_back(left);
    if (r == 0) continue;
    const auto b = static_cast<std::uint32_t>(2 * r);
    mesh.add_triangle(b - 2, b, b - 1, o.surface, static_cast<float>(place.mu));
    mesh.add_triangle(b - 1, b, b + 1, o.surface, static_cast<float>(place.mu));
  }
  return mesh;
}

}  // namespace

SurfaceMesh load_rdf(const std::filesystem::path& file, const RdfOptions& options) {
  const RdfText rdf = parse(file);
  const Units units = read_units(rdf);
  const Section* params = rdf.section("PARAMETERS");
  Placement place;
  place.mu = number_key(rdf, params, "MU", 1.0, 0.0, 10.0);
  place.offset_m = number_key(rdf, params, "OFFSET", 0.0, -1e9, 1e9) * units.length_m;
  place.rotation_rad = number_key(rdf, params, "ROTATION_ANGLE_XY_PLANE", 0.0, -1e6, 1e6) * units.angle_rad;
  const Section* model = rdf.section("MODEL");
  if (!model) rdf.fail(0, "no [MODEL] section (METHOD '2D' or '3D')");
  const std::string method = string_key(rdf, model, "METHOD", "");
  if (method == "3D") return load_3d(rdf, units, place, options);
  if (method == "2D") return load_2d(rdf, units, place, options);
  rdf.fail(model->keys.count("METHOD") ? model->keys.at("METHOD").line : model->line,
           "[MODEL] METHOD '" + printable(method) + "' is not supported; allowed: '2D', '3D'");
}

void write_rdf_3d(const std::filesystem::path& file, const SurfaceMesh& mesh, const std::string& comment) {
  std::ofstream out(file);
  if (!out) throw RuntimeFailure("cannot write " + file.string());
  char line[160];
  std::string text = comment;  // a quote or `$` would end the string or start a comment
  for (char& c : text)
    if (c == '\'' || c == '$' || c == '\n') c = '_';
  out << "$---------------------------------------------------------------------MDI_HEADER\n"
      << "[MDI_HEADER]\nFILE_TYPE = 'rdf'\nFILE_VERSION = 5.00\nFILE_FORMAT = 'ASCII'\n"
      << "(COMMENTS)\n{comment_string}\n'" << text << "'\n"
      << "$--------------------------------------------------------------------------UNITS\n"
      << "[UNITS]\nLENGTH = 'meter'\nFORCE = 'newton'\nANGLE = 'degree'\nMASS = 'kg'\nTIME = 'sec'\n"
      << "$--------------------------------------------------------------------------MODEL\n"
      << "[MODEL]\nMETHOD = '3D'\n"
      << "$--------------------------------------------------------------------------NODES\n"
      << "[NODES]\nNUMBER_OF_NODES = " << mesh.vertices.size() << "\n{ node x_value y_value z_value }\n";
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    const auto& p = mesh.vertices[i];
    std::snprintf(line, sizeof line, "%zu %.6f %.6f %.6f\n", i + 1, p[0], p[1], p[2]);
    out << line;
  }
  out << "$-----------------------------------------------------------------------ELEMENTS\n"
      << "[ELEMENTS]\nNUMBER_OF_ELEMENTS = " << mesh.triangles.size() << "\n{ node_1 node_2 node_3 mu }\n";
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    std::snprintf(line, sizeof line, "%u %u %u %.4f\n", tri[0] + 1, tri[1] + 1, tri[2] + 1,
                  static_cast<double>(mesh.triangle_friction[t]));
    out << line;
  }
  out.close();
  if (!out) throw RuntimeFailure("writing " + file.string() + " failed");
}

}  // namespace cabsim::terrain
