#pragma once
// The cab's screen geometry (calibration/cab.toml, CONTRACT format) and the frustum of each screen
// by Kooima's generalized perspective projection ("Generalized Perspective Projection", 2008):
// from the eye point and three measured corners of a screen's visible area (lower-left,
// lower-right, upper-left) follow the screen's orthonormal basis (vr right, vu up, vn normal
// toward the eye), the eye's distance d to the screen plane and the frustum extents at the near
// plane n:  l = (vr·va) n/d, r = (vr·vb) n/d, b = (vu·va) n/d, t = (vu·vc) n/d, where va, vb, vc
// are the corners relative to the eye. The projection is glFrustum(l, r, b, t, n, f); the view
// rotates cab coordinates into the screen basis after moving the eye to the origin.
//
// Cab frame: x forward, y left, z up, metres. No GL here: render/ and the engineer tools share it.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include "sim/core/config.hpp"

namespace cabsim::calibration {

struct ScreenDef {
  std::string name;
  Eigen::Vector3d lower_left = Eigen::Vector3d::Zero();
  Eigen::Vector3d lower_right = Eigen::Vector3d::Zero();
  Eigen::Vector3d upper_left = Eigen::Vector3d::Zero();
  // Optional, for the live display's window per screen (render/live_display.hpp): the X display
  // and screen the window goes on ("host:display.screen" or ":display.screen"; "" = $DISPLAY) and
  // the window's x, y, width, height in pixels on that screen (none: laid out side by side).
  std::string display;
  std::optional<std::array<int, 4>> window;
};

struct CabDef {
  std::string file;  // where it was read from ("" when built in code)
  Eigen::Vector3d eye = Eigen::Vector3d(0.0, 0.0, 1.2);
  double near = 0.1;
  double far = 5000.0;
  std::vector<ScreenDef> screens;
};

struct ScreenFrustum {
  std::string name;
  double left = 0, right = 0, bottom = 0, top = 0, near = 0, far = 0;
  double shear_x = 0;      // (r + l) / (r - l)
  double shear_y = 0;      // (t + b) / (t - b)
  double heading_deg = 0;  // of the screen normal seen from the eye: 0 ahead, positive to the left
  double distance = 0;     // eye to screen plane, m
  double width = 0, height = 0;  // screen size, m
  Eigen::Vector3d vr, vu, vn;    // screen basis in the cab frame (vn points at the eye)
  Eigen::Matrix4d projection;    // OpenGL convention (column vectors), eye -> clip
  Eigen::Matrix4d view;          // cab -> this screen's eye coordinates
};

// The frustum of one screen. Throws std::invalid_argument with a sentence saying what is wrong
// (degenerate corners, corners not at a right angle, eye on or behind the screen plane).
ScreenFrustum compute_frustum(const ScreenDef& screen, const Eigen::Vector3d& eye, double near, double far);
std::vector<ScreenFrustum> compute_frusta(const CabDef& cab);

// glFrustum's matrix.
Eigen::Matrix4d frustum_matrix(double l, double r, double b, double t, double n, double f);

// Normalized device coordinates of a cab-frame point seen through a screen (x, y, z in -1..1
// inside the frustum).
Eigen::Vector3d project_ndc(const ScreenFrustum& frustum, const Eigen::Vector3d& point_cab);

// Strict reader: unknown keys, missing keys, values out of range, no screen at all, duplicate
// names and impossible geometry are InputErrors at the file and line concerned.
CabDef parse_cab(const TomlDocument& doc);
CabDef load_cab(const std::filesystem::path& file);

// The default calibration file (calibration/cab.toml, found from anywhere).
std::filesystem::path default_cab_path();

// CONTRACT's `cabsim screens` document.
nlohmann::ordered_json screens_json(const CabDef& cab, const std::vector<ScreenFrustum>& frusta);
// The same for a reader (`cabsim screens --table`): a line per screen with its heading, its
// horizontal and vertical fields of view (degrees, from the eye), its distance and size, and the
// off-axis shears, in aligned columns under a header.
std::string screens_table(const std::vector<ScreenFrustum>& frusta);

// A cab file in CONTRACT's format that parse_cab reads back to the same values.
std::string cab_to_toml(const CabDef& cab);

}  // namespace cabsim::calibration
