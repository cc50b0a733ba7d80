#include "sim/terrain/import_vrml.hpp"

#include <zlib.h>

#include <Eigen/Geometry>
#include <charconv>
#include <cmath>
#include <map>
#include <memory>
#include <vector>

#include "sim/core/error.hpp"
#include "sim/core/error_text.hpp"
#include "sim/core/input_file.hpp"

namespace cabsim::terrain {

namespace {
// The shipped 80k-triangle terrain is 7 MB of text (a million triangles would be about 90 MB);
// 128 MiB bounds what a small gzip file may inflate to (1 MB of zeros inflates to 1 GB).
constexpr std::size_t kMaxVrmlTextBytes = 128 * kMiB;
// Deeper nesting than any modelling tool writes; the parser recurses once per level.
constexpr int kMaxNesting = 256;
// The expanded scene (DEF/USE copies included) a driving surface may have: 4 M triangles and
// vertices, about 170 MB of mesh, 50 times the shipped terrain.
constexpr std::size_t kMaxTriangles = 4u << 20, kMaxVertices = 4u << 20;
// Node visits, USE copies counted: a thousand times the shipped terrain's few hundred nodes.
constexpr std::size_t kMaxNodesVisited = 1u << 20;
// Ear clipping costs n^2 to n^3 in a face's corners; 1024 corners take well under a second.
constexpr std::size_t kMaxEarClipCorners = 1024;
}  // namespace

std::string read_maybe_gzip(const std::filesystem::path& file) {
  check_input_file(file, kMaxVrmlTextBytes, "VRML file");
  // gzread passes a file without the gzip magic through unchanged, so one path serves both.
  gzFile in = gzopen(file.string().c_str(), "rb");
  if (!in) throw InputError(file.string(), 0, 0, "cannot open file");
  std::string text;
  char buffer[1 << 16];
  int n = 0;
  while ((n = gzread(in, buffer, sizeof buffer)) > 0) {
    if (text.size() + static_cast<std::size_t>(n) > kMaxVrmlTextBytes) {
      gzclose(in);
      throw InputError(file.string(), 0, 0, "VRML text inflates to more than the limit of " +
                                                byte_size_text(static_cast<double>(kMaxVrmlTextBytes)));
    }
    text.append(buffer, static_cast<std::size_t>(n));
  }
  int code = 0;
  const char* message = gzerror(in, &code);
  const std::string why = message ? message : "";
  gzclose(in);
  if (n < 0 || (code != Z_OK && code != Z_STREAM_END))
    throw InputError(file.string(), 0, 0, "cannot read (truncated or corrupt gzip stream: " + why + ")");
  return text;
}

namespace {

struct Node;
using NodePtr = std::shared_ptr<Node>;

struct Field {
  std::vector<double> numbers;
  std::vector<NodePtr> nodes;
  int line = 0;
};

struct Node {
  std::string type;
  int line = 0;
  std::map<std::string, Field> fields;
  const Field* find(const std::string& name) const {
    auto it = fields.find(name);
    return it == fields.end() ? nullptr : &it->second;
  }
};

enum class Tok { Word, Number, String, LBrace, RBrace, LBracket, RBracket, End };

// A VRML97 lexer and parser over the whole text. Commas are white space (VRML 2.0 §5.1.1).
class Parser {
public:
  Parser(std::string text, std::string file) : text_(std::move(text)), file_(std::move(file)) {}

  std::vector<NodePtr> parse_scene() {
    if (text_.rfind("#VRML V2.0", 0) != 0)
      fail(1, "not a VRML 2.0 file (the first line must start with \"#VRML V2.0\"; VRML 1.0 is not supported)");
    std::vector<NodePtr> roots;
    while (peek() != Tok::End) {
      if (skip_route_or_proto()) continue;
      roots.push_back(parse_node());
    }
    return roots;
  }

  [[noreturn]] void fail(int line, const std::string& what) const { throw InputError(file_, line, 0, what); }

private:
  // --- lexer -----------------------------------------------------------------------------
  void skip_space() {
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == '\n') {
        ++line_;
        ++pos_;
      } else if (c == ' ' || c == '\t' || c == '\r' || c == ',') {
        ++pos_;
      } else if (c == '#') {
        while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
      } else {
        break;
      }
    }
  }
  Tok peek() {
    skip_space();
    if (pos_ >= text_.size()) return Tok::End;
    switch (text_[pos_]) {
      case '{': return Tok::LBrace;
      case '}': return Tok::RBrace;
      case '[': return Tok::LBracket;
      case ']': return Tok::RBracket;
      case '"': return Tok::String;
      default: break;
    }
    const char c = text_[pos_];
    return (c == '-' || c == '+' || c == '.' || (c >= '0' && c <= '9')) ? Tok::Number : Tok::Word;
  }
  std::string_view word() {
    peek();
    const std::size_t start = pos_;
    while (pos_ < text_.size()) {
      const char c = text_[pos_];
      if (c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == ',' || c == '#' || c == '{' || c == '}' ||
          c == '[' || c == ']' || c == '"')
        break;
      ++pos_;
    }
    return std::string_view(text_).substr(start, pos_ - start);
  }
  bool word_is(const char* w) {
    if (peek() != Tok::Word) return false;
    const std::size_t save = pos_;
    const int save_line = line_;
    const bool same = word() == w;
    pos_ = save;
    line_ = save_line;
    return same;
  }
  double number() {
    const int at = line_;
    const std::string_view w = word();
    double v = 0.0;
    std::string_view digits = w.front() == '+' ? w.substr(1) : w;
    if (digits.size() > 2 && digits[0] == '0' && (digits[1] == 'x' || digits[1] == 'X')) {  // SFImage pixels
      unsigned long long h = 0;
      auto [end, ec] = std::from_chars(digits.data() + 2, digits.data() + digits.size(), h, 16);
      if (ec != std::errc() || end != digits.data() + digits.size()) fail(at, "bad number " + quoted_text(w));
      return static_cast<double>(h);
    }
    auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
    if (ec != std::errc() || end != digits.data() + digits.size() || !std::isfinite(v))
      fail(at, "bad number " + quoted_text(w));
    return v;
  }
  void string_literal() {
    const int at = line_;
    ++pos_;  // opening quote
    while (pos_ < text_.size() && text_[pos_] != '"') {
      if (text_[pos_] == '\\') ++pos_;
      if (pos_ < text_.size() && text_[pos_] == '\n') ++line_;
      ++pos_;
    }
    if (pos_ >= text_.size()) fail(at, "string not closed before the end of the file");
    ++pos_;
  }
  void expect(Tok t, const char* what, int opened_at) {
    const Tok got = peek();
    if (got == t) {
      ++pos_;
      return;
    }
    if (got == Tok::End)
      fail(line_, std::string("file ends early (truncated?): expected ") + what + " for what opened at line " +
                      std::to_string(opened_at));
    fail(line_, std::string("expected ") + what);
  }

  // --- parser ----------------------------------------------------------------------------
  NodePtr parse_node() {
    if (peek() != Tok::Word) fail(line_, peek() == Tok::End ? "file ends early (truncated?): expected a node" : "expected a node");
    const int at = line_;
    if (depth_ >= kMaxNesting) fail(at, "nodes nested deeper than " + std::to_string(kMaxNesting));
    std::string w(word());
    if (w == "USE") {
      const std::string name(word());
      auto it = defs_.find(name);
      if (it == defs_.end()) fail(at, "USE " + printable(name) + " before any DEF " + printable(name));
      return it->second;
    }
    std::string def_name;
    if (w == "DEF") {
      def_name = word();
      w = word();
    }
    auto node = std::make_shared<Node>();
    node->type = w;
    node->line = at;
    const Nesting nested(depth_);
    expect(Tok::LBrace, "'{' after a node type", at);
    while (peek() != Tok::RBrace) {
      if (peek() == Tok::End) fail(line_, "file ends early (truncated?): node " + printable(w) + " opened at line " + std::to_string(at) + " is not closed");
      if (peek() != Tok::Word) fail(line_, "expected a field name in " + printable(w));
      if (skip_route_or_proto()) continue;
      const int field_line = line_;
      const std::string name(word());
      Field& f = node->fields[name];
      f.line = field_line;
      parse_value(f);
    }
    ++pos_;
    if (!def_name.empty()) defs_[def_name] = node;
    return node;
  }

  void parse_value(Field& f) {
    switch (peek()) {
      case Tok::LBracket: {
        const int at = line_;
        ++pos_;
        while (peek() != Tok::RBracket) {
          const Tok t = peek();
          if (t == Tok::End) fail(line_, "file ends early (truncated?): list opened at line " + std::to_string(at) + " is not closed");
          if (t == Tok::Number) f.numbers.push_back(number());
          else if (t == Tok::String) string_literal();
          else if (word_is("TRUE") || word_is("FALSE")) f.numbers.push_back(word() == "TRUE" ? 1.0 : 0.0);
          else if (t == Tok::Word) f.nodes.push_back(parse_node());
          else fail(line_, "unexpected " + quoted_text(std::string_view(text_).substr(pos_, 1)) + " in a list");
        }
        ++pos_;
        return;
      }
      case Tok::Number:
        while (peek() == Tok::Number) f.numbers.push_back(number());
        return;
      case Tok::String: string_literal(); return;
      case Tok::Word:
        if (word_is("TRUE") || word_is("FALSE")) f.numbers.push_back(word() == "TRUE" ? 1.0 : 0.0);
        else if (word_is("NULL")) word();
        else f.nodes.push_back(parse_node());
        return;
      case Tok::End: fail(line_, "file ends early (truncated?): a field has no value");
      default: fail(line_, "unexpected " + quoted_text(std::string_view(text_).substr(pos_, 1)) + " where a field value belongs");
    }
  }

  // ROUTEs and PROTOs say nothing about the surface: skipped wherever a node or field may stand.
  bool skip_route_or_proto() {
    if (word_is("ROUTE")) {
      skip_route();
      return true;
    }
    if (word_is("PROTO") || word_is("EXTERNPROTO")) {
      skip_proto();
      return true;
    }
    return false;
  }

  void skip_route() {
    for (int i = 0; i < 4; ++i) word();  // ROUTE a.b TO c.d
  }
  // PROTO name [ interface ] { body }; EXTERNPROTO name [ interface ] "url" or [ urls ].
  void skip_proto() {
    const int at = line_;
    const bool external = word() == "EXTERNPROTO";
    word();
    skip_balanced(Tok::LBracket, Tok::RBracket, at);
    if (!external) {
      skip_balanced(Tok::LBrace, Tok::RBrace, at);
    } else if (peek() == Tok::String) {
      string_literal();
    } else {
      skip_balanced(Tok::LBracket, Tok::RBracket, at);
    }
  }
  void skip_balanced(Tok open, Tok close, int at) {
    expect(open, open == Tok::LBracket ? "'['" : "'{'", at);
    int depth = 1;
    while (depth > 0) {
      const Tok t = peek();
      if (t == Tok::End) fail(line_, "file ends early (truncated?): PROTO at line " + std::to_string(at) + " is not closed");
      if (t == Tok::String) string_literal();
      else if (t == open) ++depth, ++pos_;
      else if (t == close) --depth, ++pos_;
      else if (t == Tok::Word || t == Tok::Number) word();
      else ++pos_;
    }
  }

  // Counts a node's level while its fields are parsed (they may hold nodes).
  struct Nesting {
    explicit Nesting(int& depth) : depth_(depth) { ++depth_; }
    ~Nesting() { --depth_; }
    int& depth_;
  };

  std::string text_;
  std::string file_;
  std::size_t pos_ = 0;
  int line_ = 1;
  int depth_ = 0;
  std::map<std::string, NodePtr> defs_;
};

// --- scene walk --------------------------------------------------------------------------

// Ear clipping of one simple polygon (convex FALSE), in the plane its Newell normal is most
// nearly square to. Returns index triples into `face`; empty when no ear is found (a
// self-intersecting polygon), and the caller falls back to a fan.
std::vector<std::array<std::size_t, 3>> ear_clip(const std::vector<std::array<double, 3>>& p) {
  double n[3] = {0, 0, 0};
  for (std::size_t i = 0; i < p.size(); ++i) {
    const auto& a = p[i];
    const auto& b = p[(i + 1) % p.size()];
    n[0] += (a[1] - b[1]) * (a[2] + b[2]);
    n[1] += (a[2] - b[2]) * (a[0] + b[0]);
    n[2] += (a[0] - b[0]) * (a[1] + b[1]);
  }
  const int drop = std::abs(n[0]) > std::abs(n[1]) ? (std::abs(n[0]) > std::abs(n[2]) ? 0 : 2) : (std::abs(n[1]) > std::abs(n[2]) ? 1 : 2);
  const int ax = drop == 0 ? 1 : 0, ay = drop == 2 ? 1 : 2;
  const double sign = n[drop] >= 0 ? 1.0 : -1.0;
  const auto cross2 = [&](std::size_t a, std::size_t b, std::size_t c) {
    return sign * ((p[b][ax] - p[a][ax]) * (p[c][ay] - p[a][ay]) - (p[b][ay] - p[a][ay]) * (p[c][ax] - p[a][ax]));
  };
  std::vector<std::size_t> ring(p.size());
  for (std::size_t i = 0; i < ring.size(); ++i) ring[i] = i;
  std::vector<std::array<std::size_t, 3>> out;
  while (ring.size() > 3) {
    bool clipped = false;
    for (std::size_t k = 0; k < ring.size() && !clipped; ++k) {
      const std::size_t a = ring[(k + ring.size() - 1) % ring.size()], b = ring[k], c = ring[(k + 1) % ring.size()];
      if (cross2(a, b, c) <= 0) continue;  // reflex corner
      bool empty = true;
      for (std::size_t q : ring)
        if (q != a && q != b && q != c && cross2(a, b, q) >= 0 && cross2(b, c, q) >= 0 && cross2(c, a, q) >= 0) empty = false;
      if (!empty) continue;
      out.push_back({a, b, c});
      ring.erase(ring.begin() + static_cast<std::ptrdiff_t>(k));
      clipped = true;
    }
    if (!clipped) return {};
  }
  out.push_back({ring[0], ring[1], ring[2]});
  return out;
}

class Builder {
public:
  Builder(const Parser& parser, const VrmlOptions& o, SurfaceMesh& mesh) : parser_(parser), options_(o), mesh_(mesh) {
    // VRML is y-up (x right, y up, z towards the viewer); our world is z-up with x east and
    // y north. The proper rotation (x, y, z)_vrml -> (x, -z, y)_world keeps x, turns VRML's
    // "into the screen" (-z) into north (+y) and its up (+y) into up (+z). A z-up file maps 1:1.
    world_from_vrml_.setIdentity();
    if (o.up_axis == 'y') world_from_vrml_.linear() << 1, 0, 0, 0, 0, -1, 0, 1, 0;
  }

  void walk(const Node& node, const Eigen::Affine3d& parent, int depth) {
    if (depth > kMaxNesting) parser_.fail(node.line, "nodes nested deeper than " + std::to_string(kMaxNesting));
    // Each USE walks its node again, so a chain of doubling USEs is exponential in the file's size.
    if (++nodes_visited_ > kMaxNodesVisited)
      parser_.fail(node.line, "the scene expands to more than " + std::to_string(kMaxNodesVisited) +
                                  " nodes with its USE copies (the limit)");
    const std::string& t = node.type;
    if (t == "Transform") {
      walk_children(node, "children", parent * transform_of(node), depth);
    } else if (t == "Group" || t == "Collision" || t == "Anchor" || t == "Billboard") {
      walk_children(node, "children", parent, depth);
    } else if (t == "Switch") {
      const Field* which = node.find("whichChoice");
      const Field* choice = node.find("choice");
      const int k = which && !which->numbers.empty() ? static_cast<int>(which->numbers[0]) : -1;
      if (choice && k >= 0 && k < static_cast<int>(choice->nodes.size())) walk(*choice->nodes[static_cast<std::size_t>(k)], parent, depth + 1);
    } else if (t == "LOD") {
      const Field* level = node.find("level");
      if (level && !level->nodes.empty()) walk(*level->nodes[0], parent, depth + 1);  // the finest level
    } else if (t == "Shape") {
      const Field* geometry = node.find("geometry");
      if (geometry && !geometry->nodes.empty()) add_geometry(*geometry->nodes[0], parent);
    }
  }

private:
  void walk_children(const Node& node, const char* field, const Eigen::Affine3d& m, int depth) {
    if (const Field* f = node.find(field))
      for (const NodePtr& c : f->nodes) walk(*c, m, depth + 1);
  }

  const std::vector<double>& numbers(const Node& n, const char* name, std::size_t count, const std::vector<double>& fallback) {
    const Field* f = n.find(name);
    if (!f) return fallback;
    if (f->numbers.size() != count)
      parser_.fail(f->line, std::string(name) + " of " + n.type + " needs " + std::to_string(count) + " numbers, has " +
                                std::to_string(f->numbers.size()));
    return f->numbers;
  }

  Eigen::Affine3d transform_of(const Node& n) {
    static const std::vector<double> zero3{0, 0, 0}, one3{1, 1, 1}, rot0{0, 0, 1, 0};
    const auto& tr = numbers(n, "translation", 3, zero3);
    const auto& ce = numbers(n, "center", 3, zero3);
    const auto& sc = numbers(n, "scale", 3, one3);
    const auto& ro = numbers(n, "rotation", 4, rot0);
    const auto& so = numbers(n, "scaleOrientation", 4, rot0);
    const auto rotation = [&](const std::vector<double>& r) {
      Eigen::Vector3d axis(r[0], r[1], r[2]);
      if (axis.norm() < 1e-12) return Eigen::AngleAxisd(0.0, Eigen::Vector3d::UnitZ());
      return Eigen::AngleAxisd(r[3], axis.normalized());
    };
    // VRML 2.0 §6.52: P' = T C R SR S -SR -C P.
    Eigen::Affine3d m = Eigen::Translation3d(tr[0], tr[1], tr[2]) * Eigen::Translation3d(ce[0], ce[1], ce[2]) *
                        rotation(ro) * rotation(so) * Eigen::Scaling(sc[0], sc[1], sc[2]) * rotation(so).inverse() *
                        Eigen::Translation3d(-ce[0], -ce[1], -ce[2]);
    return m;
  }

  std::uint32_t add_vertex(const Eigen::Affine3d& m, double x, double y, double z) {
    const Eigen::Vector3d p = world_from_vrml_ * (m * Eigen::Vector3d(x, y, z));
    mesh_.vertices.push_back({p.x(), p.y(), p.z()});
    return static_cast<std::uint32_t>(mesh_.vertices.size() - 1);
  }

  void add_geometry(const Node& g, const Eigen::Affine3d& m) {
    if (g.type == "ElevationGrid") add_elevation_grid(g, m);
    else if (g.type == "IndexedFaceSet") add_face_set(g, m);
    // Other geometry (Box, Sphere, IndexedLineSet, ...) is not a driving surface: ignored.
  }

  double scalar(const Node& n, const char* name, double fallback) {
    const Field* f = n.find(name);
    if (!f) return fallback;
    if (f->numbers.size() != 1) parser_.fail(f->line, std::string(name) + " of " + n.type + " needs one number");
    return f->numbers[0];
  }

  void add_elevation_grid(const Node& g, const Eigen::Affine3d& m) {
    const double xd = scalar(g, "xDimension", 0), zd = scalar(g, "zDimension", 0);
    const double xs = scalar(g, "xSpacing", 1.0), zs = scalar(g, "zSpacing", 1.0);
    if (xd < 2 || zd < 2 || xd != std::floor(xd) || zd != std::floor(zd) || xd * zd > 1e8)
      parser_.fail(g.line, "ElevationGrid xDimension and zDimension must be whole numbers 2 .. 10000 (have " +
                               std::to_string(xd) + ", " + std::to_string(zd) + ")");
    if (!(xs > 0.0) || !(zs > 0.0)) parser_.fail(g.line, "ElevationGrid xSpacing and zSpacing must be > 0");
    const int nx = static_cast<int>(xd), nz = static_cast<int>(zd);
    const Field* h = g.find("height");
    const std::size_t have = h ? h->numbers.size() : 0;
    if (have != static_cast<std::size_t>(nx) * nz)
      parser_.fail(h ? h->line : g.line, "ElevationGrid height has " + std::to_string(have) + " values, xDimension*zDimension = " +
                                             std::to_string(static_cast<std::size_t>(nx) * nz));
    check_room(g, static_cast<std::size_t>(nx) * nz, 2 * static_cast<std::size_t>(nx - 1) * (nz - 1));
    const auto base = static_cast<std::uint32_t>(mesh_.vertices.size());
    for (int j = 0; j < nz; ++j)
      for (int i = 0; i < nx; ++i) add_vertex(m, i * xs, h->numbers[static_cast<std::size_t>(j) * nx + i], j * zs);
    for (int j = 0; j + 1 < nz; ++j)
      for (int i = 0; i + 1 < nx; ++i) {
        const std::uint32_t a = base + static_cast<std::uint32_t>(j * nx + i), b = a + 1, c = a + static_cast<std::uint32_t>(nx), d = c + 1;
        mesh_.add_triangle(a, c, b, options_.surface, 1.0f);
        mesh_.add_triangle(b, c, d, options_.surface, 1.0f);
      }
  }

  void add_face_set(const Node& g, const Eigen::Affine3d& m) {
    const Field* coord = g.find("coord");
    if (!coord || coord->nodes.empty()) return;  // no coordinates: nothing to draw (VRML allows it)
    const Node& c = *coord->nodes[0];
    const Field* point = c.find("point");
    const std::size_t n_points = point ? point->numbers.size() / 3 : 0;
    if (point && point->numbers.size() % 3 != 0)
      parser_.fail(point->line, "Coordinate point has " + std::to_string(point->numbers.size()) + " numbers, not a multiple of 3");
    const Field* index = g.find("coordIndex");
    if (!index) return;
    // A face of k corners gives at most k - 2 triangles, so the index count bounds them all.
    check_room(g, n_points, index->numbers.size());
    const auto base = static_cast<std::uint32_t>(mesh_.vertices.size());
    for (std::size_t i = 0; i < n_points; ++i)
      add_vertex(m, point->numbers[3 * i], point->numbers[3 * i + 1], point->numbers[3 * i + 2]);
    const Field* convex_field = g.find("convex");
    const bool convex = !convex_field || convex_field->numbers.empty() || convex_field->numbers[0] != 0.0;
    std::vector<std::uint32_t> face;
    const auto flush = [&] {
      if (!convex && face.size() > 3) {
        if (face.size() > kMaxEarClipCorners)
          parser_.fail(index->line, "a face marked convex FALSE has " + std::to_string(face.size()) +
                                        " corners, more than the limit of " + std::to_string(kMaxEarClipCorners) +
                                        " for triangulating it (split it into smaller faces)");
        std::vector<std::array<double, 3>> corners;
        for (std::uint32_t v : face) corners.push_back(mesh_.vertices[v]);
        const auto ears = ear_clip(corners);
        for (const auto& e : ears) mesh_.add_triangle(face[e[0]], face[e[1]], face[e[2]], options_.surface, 1.0f);
        if (!ears.empty()) {
          face.clear();
          return;
        }
      }
      // Fan triangulation: exact for the convex polygons VRML assumes by default (convex TRUE).
      for (std::size_t k = 2; k < face.size(); ++k) mesh_.add_triangle(face[0], face[k - 1], face[k], options_.surface, 1.0f);
      face.clear();
    };
    for (double v : index->numbers) {
      if (v == -1.0) {
        flush();
        continue;
      }
      if (v < 0 || v != std::floor(v) || v >= static_cast<double>(n_points))
        parser_.fail(index->line, "coordIndex " + std::to_string(static_cast<long long>(v)) + " is out of range 0 .. " +
                                      std::to_string(static_cast<long long>(n_points) - 1) + " (the Coordinate has " +
                                      std::to_string(n_points) + " points)");
      face.push_back(base + static_cast<std::uint32_t>(v));
    }
    flush();
  }

  // Refuses geometry that would take the mesh past its limits, before any of it is added.
  void check_room(const Node& g, std::size_t vertices, std::size_t triangles) const {
    if (mesh_.vertices.size() + vertices > kMaxVertices)
      parser_.fail(g.line, "the scene has more than " + std::to_string(kMaxVertices) +
                               " vertices with its USE copies (the limit)");
    if (mesh_.triangles.size() + triangles > kMaxTriangles)
      parser_.fail(g.line, "the scene has more than " + std::to_string(kMaxTriangles) +
                               " triangles with its USE copies (the limit)");
  }

  const Parser& parser_;
  std::size_t nodes_visited_ = 0;
  VrmlOptions options_;
  SurfaceMesh& mesh_;
  Eigen::Affine3d world_from_vrml_;
};

}  // namespace

SurfaceMesh load_vrml(const std::filesystem::path& file, const VrmlOptions& options) {
  if (options.up_axis != 'y' && options.up_axis != 'z')
    throw InputError(file.string(), 0, 0, "VRML up axis must be 'y' or 'z'");
  Parser parser(read_maybe_gzip(file), file.string());
  const std::vector<NodePtr> roots = parser.parse_scene();
  SurfaceMesh mesh;
  mesh.source = file.string();
  Builder builder(parser, options, mesh);
  for (const NodePtr& n : roots) builder.walk(*n, Eigen::Affine3d::Identity(), 0);
  if (mesh.triangles.empty())
    throw InputError(file.string(), 0, 0, "no ElevationGrid or IndexedFaceSet with faces in the scene");
  return mesh;
}

}  // namespace cabsim::terrain
