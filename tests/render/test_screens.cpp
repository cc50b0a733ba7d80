// Screen frusta by Kooima's generalized perspective projection, against hand-computed cases and
// the four-LCD cab paper's shear formulas.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "calibration/cab.hpp"
#include "sim/core/error.hpp"

using namespace cabsim;
using namespace cabsim::calibration;
using Eigen::Vector3d;

namespace {
constexpr double kPi = 3.14159265358979323846;

std::string error_of(const std::string& text) {
  try {
    parse_cab(parse_toml_text(text, "cab.toml"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

ScreenDef screen(const std::string& name, Vector3d ll, Vector3d lr, Vector3d ul) { return {name, ll, lr, ul}; }

// The four-LCD cab of the paper: the eye at the origin looking along +x, front plane x = b,
// panels of width W and height H whose bottom is `drop` below the eye. Distances measured on the
// visible area. Cab frame: x forward, y left, z up.
//   W: the width of each panel (all four the same LCD),
//   a: the lateral distance from the left edge of the front-left panel to the eye, measured to the
//      right in the front plane (a = W: the eye straight behind the joint of the front pair),
//   b: the distance from the eye to the front plane (the side panels, W wide, reach from the front
//      plane back to b - W).
// Horizontal frustum extents follow from similar triangles with the near plane: front-left
// l = -a, r = W - a; front-right l = W - a, r = 2W - a; left side (looking along +y, right is
// +x) l = b - W, r = b; right side (looking along -y, right is -x) l = -b, r = W - b; all times
// n/d. Then shear = (r + l)/(r - l):
//   shear_FL = 1 - 2a/W,  shear_FR = 3 - 2a/W,  shear_L = 2b/W - 1,  shear_R = 1 - 2b/W.
// (The paper's text is not at hand in this project's references; a, b and W are defined here
// so that its two front formulas hold, and the side formulas follow the same way from b.)
CabDef paper_cab(double W, double H, double a, double b, double drop) {
  CabDef cab;
  cab.eye = Vector3d::Zero();
  const double yl = a;          // y of the front-left panel's left edge
  const double z0 = -drop, z1 = -drop + H;
  cab.screens.push_back(screen("left", {b - W, yl, z0}, {b, yl, z0}, {b - W, yl, z1}));
  cab.screens.push_back(screen("front_left", {b, yl, z0}, {b, yl - W, z0}, {b, yl, z1}));
  cab.screens.push_back(screen("front_right", {b, yl - W, z0}, {b, yl - 2 * W, z0}, {b, yl - W, z1}));
  cab.screens.push_back(screen("right", {b, yl - 2 * W, z0}, {b - W, yl - 2 * W, z0}, {b, yl - 2 * W, z1}));
  return cab;
}
}  // namespace

TEST(Screens, SymmetricScreenGivesSymmetricExtents) {
  const ScreenFrustum f =
      compute_frustum(screen("s", {1.0, 0.4, -0.3}, {1.0, -0.4, -0.3}, {1.0, 0.4, 0.3}), Vector3d::Zero(), 0.1, 100.0);
  EXPECT_NEAR(f.left, -f.right, 1e-12);
  EXPECT_NEAR(f.bottom, -f.top, 1e-12);
  EXPECT_NEAR(f.right, 0.4 * 0.1 / 1.0, 1e-12);  // half width * n / d
  EXPECT_NEAR(f.top, 0.3 * 0.1 / 1.0, 1e-12);
  EXPECT_NEAR(f.shear_x, 0.0, 1e-12);
  EXPECT_NEAR(f.shear_y, 0.0, 1e-12);
  EXPECT_NEAR(f.heading_deg, 0.0, 1e-12);
  EXPECT_NEAR(f.distance, 1.0, 1e-12);
  // glFrustum of a symmetric frustum: 2n/(r-l) = d/half_width, no off-axis terms.
  EXPECT_NEAR(f.projection(0, 0), 1.0 / 0.4, 1e-12);
  EXPECT_NEAR(f.projection(1, 1), 1.0 / 0.3, 1e-12);
  EXPECT_NEAR(f.projection(0, 2), 0.0, 1e-12);
  EXPECT_NEAR(f.projection(1, 2), 0.0, 1e-12);
  EXPECT_NEAR(f.projection(3, 2), -1.0, 1e-12);
  // The view looks along +x: the cab's forward axis becomes eye -z, left becomes -x (right +x).
  const Eigen::Vector4d ahead = f.view * Eigen::Vector4d(5, 0, 0, 1);
  EXPECT_NEAR(ahead.z(), -5.0, 1e-12);
  const Eigen::Vector4d left = f.view * Eigen::Vector4d(0, 1, 0, 1);
  EXPECT_NEAR(left.x(), -1.0, 1e-12);
}

TEST(Screens, FourLcdShearFormulasAgreeWithTheGeneralResult) {
  const double W = 0.698, H = 0.393;
  for (double a : {0.2, 0.5, 0.698, 0.9, 1.2})
    for (double b : {0.45, 0.6, 0.75}) {
      const CabDef cab = paper_cab(W, H, a, b, 0.2);
      const auto f = compute_frusta(cab);
      ASSERT_EQ(f.size(), 4u);
      EXPECT_NEAR(f[1].shear_x, 1.0 - 2.0 * a / W, 1e-12) << "a=" << a;
      EXPECT_NEAR(f[2].shear_x, 3.0 - 2.0 * a / W, 1e-12) << "a=" << a;
      EXPECT_NEAR(f[0].shear_x, 2.0 * b / W - 1.0, 1e-12) << "b=" << b;
      EXPECT_NEAR(f[3].shear_x, 1.0 - 2.0 * b / W, 1e-12) << "b=" << b;
      // All four share the vertical extents (same panel height, same eye height): same shear_y.
      for (const auto& s : f) EXPECT_NEAR(s.shear_y, (H - 2 * 0.2) / H, 1e-12);
      EXPECT_NEAR(f[0].heading_deg, 90.0, 1e-9);
      EXPECT_NEAR(f[1].heading_deg, 0.0, 1e-9);
      EXPECT_NEAR(f[3].heading_deg, -90.0, 1e-9);
    }
}

TEST(Screens, DefaultCabIsThePapersLayout) {
  const CabDef cab = load_cab(default_cab_path());
  ASSERT_EQ(cab.screens.size(), 4u);
  const auto f = compute_frusta(cab);
  const double W = 0.698, a = 0.698 - cab.eye.y(), b = 0.6 - cab.eye.x();
  EXPECT_NEAR(f[1].shear_x, 1.0 - 2.0 * a / W, 1e-9);
  EXPECT_NEAR(f[2].shear_x, 3.0 - 2.0 * a / W, 1e-9);
  EXPECT_NEAR(f[0].shear_x, 2.0 * b / W - 1.0, 1e-9);
  EXPECT_NEAR(f[3].shear_x, 1.0 - 2.0 * b / W, 1e-9);
}

TEST(Screens, TiltedScreenMatchesHandComputation) {
  // A screen 1 m ahead, leaning back 30 degrees about its bottom edge (a windscreen), 0.8 m wide,
  // 0.5 m tall along its slope, its bottom edge 0.2 m below the eye.
  const double t = 30.0 * kPi / 180.0;
  const Vector3d ll(1.0, 0.4, -0.2), lr(1.0, -0.4, -0.2);
  const Vector3d ul = ll + 0.5 * Vector3d(std::sin(t), 0.0, std::cos(t));
  const ScreenFrustum f = compute_frustum(screen("tilted", ll, lr, ul), Vector3d::Zero(), 0.1, 100.0);
  // Normal toward the eye: (-cos t, 0, sin t); distance = -(ll . n) = cos t + 0.2 sin t... with sign:
  const Vector3d n(-std::cos(t), 0.0, std::sin(t));
  EXPECT_NEAR((f.vn - n).norm(), 0.0, 1e-12);
  const double d = -ll.dot(n);
  EXPECT_NEAR(f.distance, d, 1e-12);
  const Vector3d up(std::sin(t), 0.0, std::cos(t));
  EXPECT_NEAR(f.bottom, ll.dot(up) * 0.1 / d, 1e-12);
  EXPECT_NEAR(f.top, ul.dot(up) * 0.1 / d, 1e-12);
  EXPECT_NEAR(f.left, -0.4 * 0.1 / d, 1e-12);
  EXPECT_NEAR(f.right, 0.4 * 0.1 / d, 1e-12);
  EXPECT_NEAR(f.heading_deg, 0.0, 1e-9);
  // The view is a rigid motion.
  const Eigen::Matrix3d r = f.view.block<3, 3>(0, 0);
  EXPECT_NEAR((r * r.transpose() - Eigen::Matrix3d::Identity()).norm(), 0.0, 1e-12);
  EXPECT_NEAR(r.determinant(), 1.0, 1e-12);
  // Its corners land on the corners of NDC.
  EXPECT_NEAR((project_ndc(f, ll).head<2>() - Eigen::Vector2d(-1, -1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((project_ndc(f, lr).head<2>() - Eigen::Vector2d(1, -1)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((project_ndc(f, ul).head<2>() - Eigen::Vector2d(-1, 1)).norm(), 0.0, 1e-12);
}

TEST(Screens, RotatedScreenHeadingAndSymmetry) {
  // A screen turned 30 degrees to the left, centred on that direction: symmetric, heading 30.
  const double h = 30.0 * kPi / 180.0;
  const Vector3d c(2.0 * std::cos(h), 2.0 * std::sin(h), 0.0), right(std::sin(h), -std::cos(h), 0.0), up(0, 0, 1);
  const ScreenFrustum f =
      compute_frustum(screen("r", c - 0.5 * right - 0.3 * up, c + 0.5 * right - 0.3 * up, c - 0.5 * right + 0.3 * up),
                      Vector3d::Zero(), 0.5, 10.0);
  EXPECT_NEAR(f.heading_deg, 30.0, 1e-9);
  EXPECT_NEAR(f.left, -0.5 * 0.5 / 2.0, 1e-12);
  EXPECT_NEAR(f.shear_x, 0.0, 1e-12);
}

TEST(Screens, PointsOnAScreenProjectToTheirNdc) {
  const CabDef cab = load_cab(default_cab_path());
  const auto frusta = compute_frusta(cab);
  for (std::size_t i = 0; i < frusta.size(); ++i) {
    const ScreenDef& s = cab.screens[i];
    for (double u : {0.0, 0.25, 0.5, 0.9, 1.0})
      for (double v : {0.0, 0.3, 1.0}) {
        const Vector3d p = s.lower_left + u * (s.lower_right - s.lower_left) + v * (s.upper_left - s.lower_left);
        const Vector3d ndc = project_ndc(frusta[i], p);
        EXPECT_NEAR(ndc.x(), 2 * u - 1, 1e-9) << s.name;
        EXPECT_NEAR(ndc.y(), 2 * v - 1, 1e-9) << s.name;
        // Farther along the same ray: the same pixel, deeper.
        const Vector3d far_point = cab.eye + 40.0 * (p - cab.eye);
        const Vector3d ndc_far = project_ndc(frusta[i], far_point);
        EXPECT_NEAR(ndc_far.x(), ndc.x(), 1e-9);
        EXPECT_NEAR(ndc_far.y(), ndc.y(), 1e-9);
        EXPECT_GT(ndc_far.z(), ndc.z());
      }
  }
}

TEST(Screens, WorldPointOnAJointProjectsToTheSharedEdgeOfBoth) {
  const CabDef cab = load_cab(default_cab_path());
  const auto f = compute_frusta(cab);
  // Joints in file order: left|front_left, front_left|front_right, front_right|right.
  for (std::size_t i = 0; i + 1 < f.size(); ++i) {
    const ScreenDef& a = cab.screens[i];
    for (double v : {0.1, 0.5, 0.8}) {
      const Vector3d on_edge = a.lower_right + v * (a.upper_left - a.lower_left);
      const Vector3d world_point = cab.eye + 25.0 * (on_edge - cab.eye);  // far out along the joint
      const Vector3d pa = project_ndc(f[i], world_point), pb = project_ndc(f[i + 1], world_point);
      EXPECT_NEAR(pa.x(), 1.0, 1e-9) << a.name;
      EXPECT_NEAR(pb.x(), -1.0, 1e-9) << cab.screens[i + 1].name;
      EXPECT_NEAR(pa.y(), pb.y(), 1e-9);
    }
  }
}

TEST(Screens, JsonHasEveryContractKeyInOrder) {
  const CabDef cab = load_cab(default_cab_path());
  const auto j = screens_json(cab, compute_frusta(cab));
  ASSERT_TRUE(j.contains("eye"));
  EXPECT_EQ(j["eye"].size(), 3u);
  ASSERT_EQ(j["screens"].size(), 4u);
  const std::vector<std::string> keys = {"name", "lower_left", "lower_right", "upper_left", "left", "right", "bottom",
                                         "top", "near", "far", "shear_x", "shear_y", "heading_deg", "projection", "view"};
  std::vector<std::string> got;
  for (auto it = j["screens"][0].begin(); it != j["screens"][0].end(); ++it) got.push_back(it.key());
  EXPECT_EQ(got, keys);
  EXPECT_EQ(j["screens"][1]["projection"].size(), 4u);
  EXPECT_EQ(j["screens"][1]["projection"][0].size(), 4u);
  EXPECT_EQ(j["screens"][1]["name"], "front_left");
}

// The table a reader sees: a centred 0.8 m x 0.6 m screen 1 m ahead subtends 2 atan(0.4) and
// 2 atan(0.3) from the eye (43.6 and 33.4 degrees), with no shear; a screen beside the eye shears.
TEST(Screens, TableGivesFieldsOfViewAndShears) {
  std::vector<ScreenFrustum> frusta = {
      compute_frustum(screen("ahead", {1.0, 0.4, -0.3}, {1.0, -0.4, -0.3}, {1.0, 0.4, 0.3}), Vector3d::Zero(), 0.1, 100.0),
      compute_frustum(screen("offset_left", {1.0, 0.8, -0.3}, {1.0, 0.0, -0.3}, {1.0, 0.8, 0.3}), Vector3d::Zero(), 0.1, 100.0)};
  std::istringstream lines(screens_table(frusta));
  std::string header, ahead, offset;
  std::getline(lines, header);
  std::getline(lines, ahead);
  std::getline(lines, offset);
  const auto cells = [](const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> out;
    for (std::string c; in >> c;) out.push_back(c);
    return out;
  };
  const std::vector<std::string> h = cells(header);
  const std::vector<std::string> expected_header = {"screen",  "heading_deg", "h_fov_deg", "v_fov_deg", "distance_m",
                                                    "width_m", "height_m",    "shear_x",   "shear_y"};
  EXPECT_EQ(h, expected_header);
  const std::vector<std::string> a = cells(ahead), o = cells(offset);
  ASSERT_EQ(a.size(), 9u) << ahead;
  ASSERT_EQ(o.size(), 9u) << offset;
  EXPECT_EQ(a[0], "ahead");
  constexpr double kDeg = 180.0 / M_PI;
  EXPECT_NEAR(std::stod(a[2]), 2.0 * std::atan(0.4) * kDeg, 0.051);
  EXPECT_NEAR(std::stod(a[3]), 2.0 * std::atan(0.3) * kDeg, 0.051);
  EXPECT_NEAR(std::stod(a[7]), 0.0, 1e-9);
  EXPECT_NEAR(std::stod(o[2]), std::atan(0.8) * kDeg, 0.051) << "from straight ahead to 0.8 m left";
  EXPECT_NEAR(std::stod(o[7]), -1.0, 0.0005) << "l = -0.8 n, r = 0: (r + l) / (r - l)";
}

TEST(Screens, WrittenCabReadsBackTheSame) {
  CabDef cab = load_cab(default_cab_path());
  cab.eye = Vector3d(0.05, 0.1, 1.25);
  const CabDef back = parse_cab(parse_toml_text(cab_to_toml(cab), "round.toml"));
  EXPECT_EQ((back.eye - cab.eye).norm(), 0.0);
  ASSERT_EQ(back.screens.size(), cab.screens.size());
  for (std::size_t i = 0; i < cab.screens.size(); ++i) {
    EXPECT_EQ(back.screens[i].name, cab.screens[i].name);
    EXPECT_EQ((back.screens[i].upper_left - cab.screens[i].upper_left).norm(), 0.0);
  }
}

TEST(Screens, BadCabFilesAreRefusedWithFileAndLine) {
  const std::string good_screen =
      "[[screen]]\nname = \"f\"\nlower_left = [0.8, 0.9, 0.9]\nlower_right = [0.8, 0.0, 0.9]\nupper_left = [0.8, 0.9, 1.5]\n";
  // Sanity: the good one parses.
  EXPECT_EQ(error_of("eye = [0.0, 0.0, 1.2]\n" + good_screen), "<no error>");

  std::string m = error_of("eye = [0.0, 0.0, 1.2]\nnear = 0.1\n");  // no screen at all
  EXPECT_NE(m.find("cab.toml:"), std::string::npos) << m;
  EXPECT_NE(m.find("no screen"), std::string::npos) << m;

  m = error_of("eye = [0.0, 0.0, 1.2]\n" + good_screen + "upper_lft = [0.8, 0.9, 1.5]\n");
  EXPECT_NE(m.find("cab.toml:7:"), std::string::npos) << m;
  EXPECT_NE(m.find("unknown key"), std::string::npos) << m;
  EXPECT_NE(m.find("upper_left"), std::string::npos) << m;  // the suggestion

  m = error_of("eye = [2.0, 0.0, 1.2]\n" + good_screen);  // eye beyond the screen
  EXPECT_NE(m.find("cab.toml:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("behind"), std::string::npos) << m;

  m = error_of("eye = [0.0, 0.0, 1.2]\n[[screen]]\nname = \"f\"\nlower_left = [0.8, 0.9, 0.9]\n"
               "lower_right = [0.8, 0.0, 0.9]\nupper_left = [0.8, 0.6, 1.5]\n");  // not a rectangle
  EXPECT_NE(m.find("cab.toml:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("rectangle"), std::string::npos) << m;

  m = error_of("eye = [0.0, 0.0, 1.2]\n" + good_screen + good_screen);  // same name twice
  EXPECT_NE(m.find("cab.toml:8:"), std::string::npos) << m;
  EXPECT_NE(m.find("twice"), std::string::npos) << m;

  m = error_of("eye = [0.0, 0.0, 1.2]\nnear = 10.0\nfar = 5.0\n" + good_screen);
  EXPECT_NE(m.find("cab.toml:3:"), std::string::npos) << m;
  EXPECT_NE(m.find("greater than near"), std::string::npos) << m;

  m = error_of("eye = [0.0, 0.0]\n" + good_screen);
  EXPECT_NE(m.find("cab.toml:1:"), std::string::npos) << m;
  EXPECT_NE(m.find("expected 3 numbers"), std::string::npos) << m;

  m = error_of("eye = [0.0, 0.0, 1.2]\nnear = -1.0\n" + good_screen);
  EXPECT_NE(m.find("cab.toml:2:"), std::string::npos) << m;
  EXPECT_NE(m.find("allowed range"), std::string::npos) << m;

  m = error_of("eye = [0.0, 0.0, 1.2]\n[[screen]]\nname = \"f\"\nlower_left = [0.8, 0.9, 0.9]\n"
               "lower_right = [0.8, 0.9, 0.9]\nupper_left = [0.8, 0.9, 1.5]\n");  // zero width
  EXPECT_NE(m.find("cab.toml:4:"), std::string::npos) << m;
  EXPECT_NE(m.find("1 cm"), std::string::npos) << m;

  m = error_of("eye = [0.0, 0.0, 1.2\n");  // TOML syntax
  EXPECT_NE(m.find("cab.toml:"), std::string::npos) << m;

  try {
    load_cab("/nonexistent/cab.toml");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/cab.toml"), std::string::npos);
  }
}
