#include "calibration/cab.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <regex>
#include <set>
#include <sstream>
#include <stdexcept>

#include "sim/core/paths.hpp"

namespace cabsim::calibration {

namespace {
constexpr double kPi = 3.14159265358979323846;
// Measured corners are never exactly square; beyond this the screen is not a rectangle and the
// projection would be visibly wrong, so it is refused.
constexpr double kMaxCornerCos = 0.02;   // about 1.1 degrees off a right angle
constexpr double kMinEdge = 0.01;        // m

Eigen::Vector3d as_vec(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

double clean(double v) { return std::abs(v) < 1e-12 ? 0.0 : v; }

nlohmann::ordered_json vec_json(const Eigen::Vector3d& v) {
  return nlohmann::ordered_json::array({clean(v.x()), clean(v.y()), clean(v.z())});
}

nlohmann::ordered_json matrix_json(const Eigen::Matrix4d& m) {
  auto rows = nlohmann::ordered_json::array();
  for (int i = 0; i < 4; ++i) {
    auto row = nlohmann::ordered_json::array();
    for (int j = 0; j < 4; ++j) row.push_back(clean(m(i, j)));
    rows.push_back(row);
  }
  return rows;
}

std::string number(double v) {
  // The shortest of 15..17 significant digits that reads back to the same double.
  std::string t;
  for (int digits = 15; digits <= 17; ++digits) {
    std::ostringstream s;
    s << std::setprecision(digits) << v;
    t = s.str();
    if (std::stod(t) == v) break;
  }
  if (t.find_first_of(".eE") == std::string::npos) t += ".0";
  return t;
}

std::string vec_toml(const Eigen::Vector3d& v) {
  std::string out = "[";
  out.append(number(v.x())).append(", ").append(number(v.y())).append(", ").append(number(v.z())).append("]");
  return out;
}
}  // namespace

Eigen::Matrix4d frustum_matrix(double l, double r, double b, double t, double n, double f) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Zero();
  m(0, 0) = 2.0 * n / (r - l);
  m(0, 2) = (r + l) / (r - l);
  m(1, 1) = 2.0 * n / (t - b);
  m(1, 2) = (t + b) / (t - b);
  m(2, 2) = -(f + n) / (f - n);
  m(2, 3) = -2.0 * f * n / (f - n);
  m(3, 2) = -1.0;
  return m;
}

ScreenFrustum compute_frustum(const ScreenDef& screen, const Eigen::Vector3d& eye, double near, double far) {
  const Eigen::Vector3d across = screen.lower_right - screen.lower_left;
  const Eigen::Vector3d up = screen.upper_left - screen.lower_left;
  if (across.norm() < kMinEdge)
    throw std::invalid_argument("lower_left and lower_right are less than 1 cm apart");
  if (up.norm() < kMinEdge) throw std::invalid_argument("lower_left and upper_left are less than 1 cm apart");
  ScreenFrustum s;
  s.name = screen.name;
  s.width = across.norm();
  s.height = up.norm();
  s.vr = across / s.width;
  s.vu = up / s.height;
  const double cos_corner = s.vr.dot(s.vu);
  if (std::abs(cos_corner) > kMaxCornerCos) {
    std::ostringstream m;
    m << "the corners do not form a rectangle: the angle at lower_left is "
      << std::acos(std::clamp(cos_corner, -1.0, 1.0)) * 180.0 / kPi << " degrees (allowed 90 +- "
      << std::asin(kMaxCornerCos) * 180.0 / kPi << ")";
    throw std::invalid_argument(m.str());
  }
  // Square the basis exactly (vu re-orthogonalised against vr) so that the view is a rotation.
  s.vn = s.vr.cross(s.vu).normalized();
  s.vu = s.vn.cross(s.vr).normalized();
  const Eigen::Vector3d va = screen.lower_left - eye;
  const Eigen::Vector3d vb = screen.lower_right - eye;
  const Eigen::Vector3d vc = screen.upper_left - eye;
  s.distance = -va.dot(s.vn);
  if (s.distance <= 1e-3) {
    std::ostringstream m;
    m << "the eye is " << (s.distance < 0 ? "behind" : "on") << " the screen plane (distance " << s.distance
      << " m; the eye must be in front, on the side from which lower_left -> lower_right runs to the right "
         "and lower_left -> upper_left runs up)";
    throw std::invalid_argument(m.str());
  }
  s.near = near;
  s.far = far;
  const double k = near / s.distance;
  s.left = s.vr.dot(va) * k;
  s.right = s.vr.dot(vb) * k;
  s.bottom = s.vu.dot(va) * k;
  s.top = s.vu.dot(vc) * k;
  s.shear_x = (s.right + s.left) / (s.right - s.left);
  s.shear_y = (s.top + s.bottom) / (s.top - s.bottom);
  const Eigen::Vector3d look = -s.vn;  // from the eye into the screen
  s.heading_deg = std::atan2(look.y(), look.x()) * 180.0 / kPi;
  s.projection = frustum_matrix(s.left, s.right, s.bottom, s.top, near, far);
  Eigen::Matrix4d rotation = Eigen::Matrix4d::Identity();
  rotation.block<1, 3>(0, 0) = s.vr.transpose();
  rotation.block<1, 3>(1, 0) = s.vu.transpose();
  rotation.block<1, 3>(2, 0) = s.vn.transpose();
  Eigen::Matrix4d translation = Eigen::Matrix4d::Identity();
  translation.block<3, 1>(0, 3) = -eye;
  s.view = rotation * translation;
  return s;
}

std::vector<ScreenFrustum> compute_frusta(const CabDef& cab) {
  std::vector<ScreenFrustum> out;
  out.reserve(cab.screens.size());
  for (const auto& screen : cab.screens) out.push_back(compute_frustum(screen, cab.eye, cab.near, cab.far));
  return out;
}

Eigen::Vector3d project_ndc(const ScreenFrustum& f, const Eigen::Vector3d& p) {
  const Eigen::Vector4d clip = f.projection * f.view * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  return clip.head<3>() / clip.w();
}

namespace {
// The optional window keys of a [[screen]]; refused with the file and line when malformed.
void read_window_keys(const ConfigTable& t, ScreenDef& s) {
  s.display = t.string("display", "");
  static const std::regex x_display(R"(^[A-Za-z0-9.\-]*:[0-9]+(\.[0-9]+)?$)");
  if (!s.display.empty() && !std::regex_match(s.display, x_display))
    t.fail("display", "display '" + s.display + "' is not an X display name; allowed \"[host]:display[.screen]\", e.g. \":0.1\"");
  if (!t.has("window")) return;
  const std::vector<double> v = t.reals("window", Range::between(-32768.0, 32768.0), 4, 4);
  std::array<int, 4> w{};
  for (int k = 0; k < 4; ++k) {
    if (v[k] != std::round(v[k])) t.fail("window", "window = [x, y, width, height] must be whole pixels");
    w[k] = static_cast<int>(v[k]);
  }
  if (w[2] < 16 || w[3] < 16)
    t.fail("window", "window width and height (" + std::to_string(w[2]) + " x " + std::to_string(w[3]) +
                         ") are out of range; allowed 16..32768 pixels");
  s.window = w;
}
}  // namespace

CabDef parse_cab(const TomlDocument& doc) {
  const ConfigTable root = ConfigTable::root(doc);
  CabDef cab;
  cab.file = doc.file;
  cab.eye = as_vec(root.vec3("eye", Range::between(-100.0, 100.0)));
  cab.near = root.real("near", Range{0.001, 100.0, false}, 0.1);
  cab.far = root.real("far", Range{0.01, 1.0e6, false}, 5000.0);
  if (cab.far <= cab.near * 1.001)
    root.fail("far", "far (" + number(cab.far) + ") must be greater than near (" + number(cab.near) + ")");
  const std::vector<ConfigTable> screens = root.tables("screen");
  if (screens.empty()) {
    if (root.has("screen")) root.fail("screen", "the cab has no screen; add at least one [[screen]] table");
    throw InputError(doc.file, 1, 1, "the cab has no screen; add at least one [[screen]] table");
  }
  std::set<std::string> names;
  for (const ConfigTable& t : screens) {
    ScreenDef s;
    s.name = t.string("name");
    if (s.name.empty()) t.fail("name", "a screen's name must not be empty");
    if (!names.insert(s.name).second) t.fail("name", "screen name '" + s.name + "' is used twice");
    s.lower_left = as_vec(t.vec3("lower_left", Range::between(-100.0, 100.0)));
    s.lower_right = as_vec(t.vec3("lower_right", Range::between(-100.0, 100.0)));
    s.upper_left = as_vec(t.vec3("upper_left", Range::between(-100.0, 100.0)));
    read_window_keys(t, s);
    t.finish();
    try {
      (void)compute_frustum(s, cab.eye, cab.near, cab.far);
    } catch (const std::invalid_argument& e) {
      t.fail("lower_left", std::string("screen '") + s.name + "': " + e.what());
    }
    cab.screens.push_back(std::move(s));
  }
  root.finish();
  return cab;
}

CabDef load_cab(const std::filesystem::path& file) { return parse_cab(read_toml_file(file)); }

std::filesystem::path default_cab_path() { return resolve_content_path("calibration/cab.toml"); }

nlohmann::ordered_json screens_json(const CabDef& cab, const std::vector<ScreenFrustum>& frusta) {
  nlohmann::ordered_json out;
  out["eye"] = vec_json(cab.eye);
  auto list = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < frusta.size(); ++i) {
    const ScreenFrustum& f = frusta[i];
    const ScreenDef& s = cab.screens[i];
    nlohmann::ordered_json j;
    j["name"] = f.name;
    j["lower_left"] = vec_json(s.lower_left);
    j["lower_right"] = vec_json(s.lower_right);
    j["upper_left"] = vec_json(s.upper_left);
    j["left"] = clean(f.left);
    j["right"] = clean(f.right);
    j["bottom"] = clean(f.bottom);
    j["top"] = clean(f.top);
    j["near"] = f.near;
    j["far"] = f.far;
    j["shear_x"] = clean(f.shear_x);
    j["shear_y"] = clean(f.shear_y);
    j["heading_deg"] = clean(f.heading_deg);
    j["projection"] = matrix_json(f.projection);
    j["view"] = matrix_json(f.view);
    list.push_back(std::move(j));
  }
  out["screens"] = std::move(list);
  return out;
}

std::string screens_table(const std::vector<ScreenFrustum>& frusta) {
  // The field of view from the eye is what the frustum's edges subtend at the near plane.
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  std::size_t name_width = 6;
  for (const ScreenFrustum& f : frusta) name_width = std::max(name_width, f.name.size());
  std::ostringstream o;
  o << std::left << std::setw(static_cast<int>(name_width)) << "screen" << std::right << std::setw(13) << "heading_deg"
    << std::setw(13) << "h_fov_deg" << std::setw(13) << "v_fov_deg" << std::setw(12) << "distance_m" << std::setw(10)
    << "width_m" << std::setw(10) << "height_m" << std::setw(10) << "shear_x" << std::setw(10) << "shear_y" << "\n";
  o << std::fixed;
  for (const ScreenFrustum& f : frusta) {
    const double h_fov = (std::atan(f.right / f.near) - std::atan(f.left / f.near)) * kDeg;
    const double v_fov = (std::atan(f.top / f.near) - std::atan(f.bottom / f.near)) * kDeg;
    o << std::left << std::setw(static_cast<int>(name_width)) << f.name << std::right << std::setprecision(1) << std::setw(13)
      << clean(f.heading_deg) << std::setw(13) << h_fov << std::setw(13) << v_fov << std::setprecision(3) << std::setw(12)
      << f.distance << std::setw(10) << f.width << std::setw(10) << f.height << std::setw(10) << clean(f.shear_x) << std::setw(10)
      << clean(f.shear_y) << "\n";
  }
  return o.str();
}

std::string cab_to_toml(const CabDef& cab) {
  std::ostringstream o;
  o << "# cab screen geometry: cab frame x forward, y left, z up, metres (CONTRACT `cabsim screens`)\n";
  o << "eye  = " << vec_toml(cab.eye) << "\n";
  o << "near = " << number(cab.near) << "\n";
  o << "far  = " << number(cab.far) << "\n";
  for (const auto& s : cab.screens) {
    o << "\n[[screen]]\n";
    o << "name        = \"" << s.name << "\"\n";
    o << "lower_left  = " << vec_toml(s.lower_left) << "\n";
    o << "lower_right = " << vec_toml(s.lower_right) << "\n";
    o << "upper_left  = " << vec_toml(s.upper_left) << "\n";
    if (!s.display.empty()) o << "display     = \"" << s.display << "\"\n";
    if (s.window)
      o << "window      = [" << (*s.window)[0] << ", " << (*s.window)[1] << ", " << (*s.window)[2] << ", " << (*s.window)[3] << "]\n";
  }
  return o.str();
}

}  // namespace cabsim::calibration
