#include "render/offscreen_renderer.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <sstream>

#include <osg/Camera>
#include <osg/CullFace>
#include <osg/Depth>
#include <osg/GLObjects>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Image>
#include <osg/MatrixTransform>
#include <osg/Program>
#include <osg/Shader>
#include <osg/Texture2D>
#include <osgUtil/RenderBin>
#include <osgViewer/Viewer>

#include "render/egl_window.hpp"
#include "render/window_targets.hpp"
#include "render/hud.hpp"
#include "render/roam_terrain.hpp"
#include "render/rut_patches.hpp"
#include "render/wheel_meshes.hpp"
#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"


namespace cabsim::render {

namespace {

osg::Matrixd to_osg(const Eigen::Matrix4d& m) {
  // OSG multiplies row vectors (v' = v M): its matrix is the transpose of the column-vector one.
  osg::Matrixd o;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) o(i, j) = m(j, i);
  return o;
}

osg::Matrixf to_osgf(const Eigen::Matrix4d& m) {
  osg::Matrixf o;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) o(i, j) = static_cast<float>(m(j, i));
  return o;
}

std::string read_shader(const std::string& name) {
  const std::string path = (data_root() / "shaders" / name).string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RuntimeFailure("cannot read shader " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// `defines` (names separated by spaces, or empty) are defined in both shaders, on the line after
// their #version.
osg::ref_ptr<osg::Program> make_program(const std::string& vert, const std::string& frag, const std::string& defines = "") {
  auto source = [&](const std::string& name) {
    std::string text = read_shader(name);
    if (defines.empty()) return text;
    const std::size_t eol = text.rfind("#version", 0) == 0 ? text.find('\n') : std::string::npos;
    if (eol == std::string::npos) throw RuntimeFailure("shader " + name + " must begin with #version");
    std::istringstream names(defines);
    std::string lines, define;
    while (names >> define) lines += "#define " + define + " 1\n";
    return text.insert(eol + 1, lines);
  };
  osg::ref_ptr<osg::Program> p = new osg::Program;
  p->addShader(new osg::Shader(osg::Shader::VERTEX, source(vert)));
  p->addShader(new osg::Shader(osg::Shader::FRAGMENT, source(frag)));
  return p;
}

osg::Vec3 vec3(const std::array<float, 3>& a) { return {a[0], a[1], a[2]}; }

// A lat-long sphere seen from inside; the vertices are directions times the radius. sky.vert
// colours it per vertex by (elevation / 90 deg)^0.6: above the horizon the stacks are spaced so
// that this is linear from one to the next (elevation = 90 deg u^(5/3), u in equal steps), and
// the gradient, steep just above the horizon, stays within 2/255 of the per-pixel one.
osg::ref_ptr<osg::Geometry> make_sky_dome(float radius) {
  const int slices = 48, stacks_below = 6, stacks_above = 16, stacks = stacks_below + stacks_above;
  osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
  for (int i = 0; i <= stacks; ++i) {
    const double el = i <= stacks_below ? -M_PI / 2 * (stacks_below - i) / stacks_below
                                        : M_PI / 2 * std::pow(static_cast<double>(i - stacks_below) / stacks_above, 5.0 / 3.0);
    for (int j = 0; j <= slices; ++j) {
      const double az = 2 * M_PI * j / slices;
      v->push_back(osg::Vec3(radius * std::cos(el) * std::cos(az), radius * std::cos(el) * std::sin(az),
                             radius * std::sin(el)));
    }
  }
  osg::ref_ptr<osg::DrawElementsUInt> tris = new osg::DrawElementsUInt(GL_TRIANGLES);
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      const unsigned a = i * (slices + 1) + j, b = a + 1, c = a + slices + 1, d = c + 1;
      for (unsigned k : {a, b, d, a, d, c}) tris->push_back(k);
    }
  osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
  g->setVertexArray(v);
  g->addPrimitiveSet(tris);
  g->setUseVertexBufferObjects(true);
  g->setUseDisplayList(false);
  g->setCullingActive(false);
  return g;
}

// Triangles with per-vertex normals in one colour, drawn from a vertex buffer.
osg::ref_ptr<osg::Geometry> one_colour_triangles(osg::Vec3Array* v, osg::Vec3Array* n, const std::array<float, 3>& color) {
  osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
  c->push_back(osg::Vec4(color[0], color[1], color[2], 1.0f));
  osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
  g->setVertexArray(v);
  g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
  g->setColorArray(c, osg::Array::BIND_OVERALL);
  g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, static_cast<int>(v->size())));
  g->setUseVertexBufferObjects(true);
  g->setUseDisplayList(false);
  return g;
}

osg::ref_ptr<osg::Geometry> make_box(const Eigen::Vector3d& size, const std::array<float, 3>& color) {
  const float hx = static_cast<float>(size.x() / 2), hy = static_cast<float>(size.y() / 2),
              hz = static_cast<float>(size.z() / 2);
  osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
  osg::ref_ptr<osg::Vec3Array> n = new osg::Vec3Array;
  const osg::Vec3 normals[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (const osg::Vec3& f : normals) {
    // Two axes spanning the face, ordered so that the face winds counter-clockwise from outside.
    osg::Vec3 u = std::abs(f.z()) > 0.5f ? osg::Vec3(1, 0, 0) : osg::Vec3(0, 0, 1);
    osg::Vec3 w = f ^ u;
    const osg::Vec3 h(hx, hy, hz);
    auto scale = [&](const osg::Vec3& p) { return osg::Vec3(p.x() * h.x(), p.y() * h.y(), p.z() * h.z()); };
    const osg::Vec3 corners[4] = {scale(f - u - w), scale(f + u - w), scale(f + u + w), scale(f - u + w)};
    // Orient: (c1-c0) x (c2-c0) must point along f.
    const bool flip = ((corners[1] - corners[0]) ^ (corners[2] - corners[0])) * f < 0;
    const int order[6] = {0, 1, 2, 0, 2, 3};
    const int flipped[6] = {0, 2, 1, 0, 3, 2};
    for (int k = 0; k < 6; ++k) {
      v->push_back(corners[flip ? flipped[k] : order[k]]);
      n->push_back(f);
    }
  }
  return one_colour_triangles(v, n, color);
}

// A cone (top radius 0) or an elliptic cylinder about z from z0 to z1, with its caps; smooth sides.
osg::ref_ptr<osg::Geometry> make_round(double rx, double ry, double z0, double z1, bool cone, const std::array<float, 3>& color) {
  constexpr int kSlices = 24;
  osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
  osg::ref_ptr<osg::Vec3Array> n = new osg::Vec3Array;
  const float fz0 = static_cast<float>(z0), fz1 = static_cast<float>(z1), h = static_cast<float>(z1 - z0);
  auto rim = [&](int k, double scale) {
    const double a = 2 * M_PI * k / kSlices;
    return osg::Vec3(static_cast<float>(scale * rx * std::cos(a)), static_cast<float>(scale * ry * std::sin(a)), 0.0f);
  };
  auto side_normal = [&](int k) {
    const double a = 2 * M_PI * k / kSlices;
    // Outward normal of the ellipse, tilted up by the cone's slope.
    osg::Vec3 out(static_cast<float>(std::cos(a) / rx), static_cast<float>(std::sin(a) / ry), 0.0f);
    out.normalize();
    if (cone) out.z() = static_cast<float>(std::min(rx, ry) / h);
    out.normalize();
    return out;
  };
  for (int k = 0; k < kSlices; ++k) {
    const osg::Vec3 a0 = rim(k, 1) + osg::Vec3(0, 0, fz0), b0 = rim(k + 1, 1) + osg::Vec3(0, 0, fz0);
    const osg::Vec3 a1 = rim(k, cone ? 0 : 1) + osg::Vec3(0, 0, fz1), b1 = rim(k + 1, cone ? 0 : 1) + osg::Vec3(0, 0, fz1);
    const osg::Vec3 na = side_normal(k), nb = side_normal(k + 1);
    for (auto [p, q] : {std::pair{a0, na}, {b0, nb}, {b1, nb}, {a0, na}, {b1, nb}, {a1, na}}) {
      v->push_back(p);
      n->push_back(q);
    }
    // Caps: the base always, the top of a cylinder.
    for (const osg::Vec3& p : {osg::Vec3(0, 0, fz0), b0, a0}) {
      v->push_back(p);
      n->push_back(osg::Vec3(0, 0, -1));
    }
    if (!cone)
      for (const osg::Vec3& p : {osg::Vec3(0, 0, fz1), a1, b1}) {
        v->push_back(p);
        n->push_back(osg::Vec3(0, 0, 1));
      }
  }
  return one_colour_triangles(v, n, color);
}

// The object's shape about its body origin, in the colours such things have on a test ground.
osg::ref_ptr<osg::Geometry> make_object(const SceneObject& o) {
  const Eigen::Vector3d& s = o.size_m;
  using Shape = SceneObject::Shape;
  switch (o.shape) {
    case Shape::cone: {
      const double r = 0.5 * std::min(s.x(), s.y());
      return make_round(r, r, -0.25 * s.z(), 0.75 * s.z(), true, {1.0f, 0.42f, 0.0f});  // traffic orange
    }
    case Shape::barrel:
      return make_round(0.5 * s.x(), 0.5 * s.y(), -0.5 * s.z(), 0.5 * s.z(), false, {0.95f, 0.35f, 0.05f});
    case Shape::post:
      return make_round(0.5 * s.x(), 0.5 * s.y(), -0.5 * s.z(), 0.5 * s.z(), false, {0.92f, 0.92f, 0.90f});
    case Shape::barrier:
      return make_box(s, {0.85f, 0.12f, 0.10f});
    case Shape::box:
      break;
  }
  return make_box(s, {0.62f, 0.46f, 0.26f});  // cardboard
}

// The name of a render bin that draws its drawables nearest first (OSG's bins sort by state).
const char* front_to_back_bin() {
  static const char* name = [] {
    osgUtil::RenderBin::addRenderBinPrototype("cabsim_front_to_back", new osgUtil::RenderBin(osgUtil::RenderBin::SORT_FRONT_TO_BACK));
    return "cabsim_front_to_back";
  }();
  return name;
}

// The whole map as a grid of every k-th height (maps ROAM cannot take), in tiles.
osg::ref_ptr<osg::Geode> grid_geode(const terrain::Heightmap& hm, int max_grid, std::size_t& triangles) {
  const int limit = std::max(2, max_grid);
  const int stride = std::max(1, (std::max(hm.columns(), hm.rows()) - 2) / (limit - 1) + 1);
  std::vector<int> cols, rows;
  for (int c = 0; c < hm.columns(); c += stride) cols.push_back(c);
  if (cols.back() != hm.columns() - 1) cols.push_back(hm.columns() - 1);
  for (int r = 0; r < hm.rows(); r += stride) rows.push_back(r);
  if (rows.back() != hm.rows() - 1) rows.push_back(hm.rows() - 1);

  // Tiles of at most kTile x kTile cells, each its own drawable, so that every channel's view
  // frustum culls the tiles it cannot see.
  constexpr unsigned kTile = 32;
  const double lo = hm.min_height_m(), span = std::max(1e-3, hm.max_height_m() - hm.min_height_m());
  osg::ref_ptr<osg::Geode> geode = new osg::Geode;
  // Back faces culled: the triangles below wind counter-clockwise seen from above (rows go north),
  // and from an eye above a height field a back face is always behind a front face.
  geode->getOrCreateStateSet()->setAttributeAndModes(new osg::CullFace(osg::CullFace::BACK));
  for (unsigned ti = 0; ti + 1 < rows.size(); ti += kTile)
    for (unsigned tj = 0; tj + 1 < cols.size(); tj += kTile) {
      const unsigned i1 = std::min<unsigned>(ti + kTile, static_cast<unsigned>(rows.size()) - 1);
      const unsigned j1 = std::min<unsigned>(tj + kTile, static_cast<unsigned>(cols.size()) - 1);
      osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
      osg::ref_ptr<osg::Vec3Array> n = new osg::Vec3Array;
      osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
      for (unsigned i = ti; i <= i1; ++i)
        for (unsigned j = tj; j <= j1; ++j) {
          const int r = rows[i], col = cols[j];
          v->push_back(osg::Vec3(static_cast<float>(hm.x_of(col)), static_cast<float>(hm.y_of(r)), hm.at(col, r)));
          // The normal of the mesh actually drawn: central differences over the stride.
          const int c0 = std::max(0, col - stride), c1 = std::min(hm.columns() - 1, col + stride);
          const int r0 = std::max(0, r - stride), r1 = std::min(hm.rows() - 1, r + stride);
          const double dzdx = (hm.at(c1, r) - hm.at(c0, r)) / ((c1 - c0) * hm.cell_m());
          const double dzdy = (hm.at(col, r1) - hm.at(col, r0)) / ((r1 - r0) * hm.cell_m());
          osg::Vec3 normal(static_cast<float>(-dzdx), static_cast<float>(-dzdy), 1.0f);
          normal.normalize();
          n->push_back(normal);
          const float t = static_cast<float>((hm.at(col, r) - lo) / span);
          c->push_back(osg::Vec4(0.30f + 0.35f * t, 0.45f + 0.15f * t, 0.20f + 0.30f * t, 1.0f));
        }
      const unsigned w = j1 - tj + 1;
      osg::ref_ptr<osg::DrawElementsUInt> tris = new osg::DrawElementsUInt(GL_TRIANGLES);
      for (unsigned i = 0; i < i1 - ti; ++i)
        for (unsigned j = 0; j + 1 < w; ++j) {
          const unsigned a = i * w + j, b = a + 1, d = a + w, e = d + 1;
          for (unsigned k : {a, b, e, a, e, d}) tris->push_back(k);
        }
      triangles += tris->size() / 3;
      osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
      g->setVertexArray(v);
      g->setNormalArray(n, osg::Array::BIND_PER_VERTEX);
      g->setColorArray(c, osg::Array::BIND_PER_VERTEX);
      g->addPrimitiveSet(tris);
      g->setUseDisplayList(false);
      g->setUseVertexBufferObjects(true);
      geode->addDrawable(g);
    }
  return geode;
}

}  // namespace

Eigen::Vector3d sun_direction(double hours, double latitude_deg, double declination_deg) {
  const double h = (hours - 12.0) * M_PI / 12.0, phi = latitude_deg * M_PI / 180.0, d = declination_deg * M_PI / 180.0;
  return {-std::cos(d) * std::sin(h), std::cos(phi) * std::sin(d) - std::sin(phi) * std::cos(d) * std::cos(h),
          std::sin(phi) * std::sin(d) + std::cos(phi) * std::cos(d) * std::cos(h)};
}

Eigen::Isometry3d world_from_vehicle(const Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(Eigen::Vector3d(p.x, p.y, p.z));
  t.rotate(Eigen::AngleAxisd(p.yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(p.roll, Eigen::Vector3d::UnitX()));
  return t;
}

struct OffscreenRenderer::Impl {
  calibration::CabDef cab;
  std::vector<calibration::ScreenFrustum> frusta;
  int width = 0, height = 0;
  SceneSettings settings;
  EglContext egl;
  osg::ref_ptr<osg::GraphicsContext> window;  // the EGL one, or the first on-screen window
  const WindowTargets* windows = nullptr;      // on-screen channels (the live display) instead of FBOs
  osg::ref_ptr<osgViewer::Viewer> viewer;
  std::vector<osg::ref_ptr<osg::Camera>> cameras;
  std::vector<osg::ref_ptr<osg::Image>> targets;
  std::vector<ChannelImage> images;

  osg::ref_ptr<osg::Group> root;
  osg::ref_ptr<osg::MatrixTransform> sky;
  osg::ref_ptr<osg::Group> terrain;      // the heightmap mesh
  osg::ref_ptr<osg::Geode> grid_ground;  // pattern mode
  osg::ref_ptr<osg::MatrixTransform> vehicle;
  osg::ref_ptr<osg::Geode> vehicle_geode;
  VehicleBody body;
  osg::ref_ptr<osg::Group> objects;  // one MatrixTransform (with its u_model) per object
  std::vector<osg::ref_ptr<osg::Uniform>> object_models;
  WheelSet wheels;  // its group under root
  std::size_t terrain_tris = 0;

  // lit: bodies and objects; lit_grid: the pattern's ground; the terrain's three (plain, cut out
  // where ruts are drawn, the rut mesh) are made by set_terrain() for its material.
  osg::ref_ptr<osg::Program> lit, lit_grid, lit_terrain, lit_rut_masked, lit_rut_shade, sky_program, sky_grid, hud_program;
  osg::ref_ptr<osg::StateSet> sky_state;
  osg::ref_ptr<osg::Uniform> u_eye, u_vehicle_model, u_fog_density;
  osg::ref_ptr<osg::Uniform> u_sun_dir, u_sun_light, u_ambient, u_zenith, u_horizon, u_fog_color;
  double time_of_day_h = -1.0;  // the last one set (-1: never)
  std::string renderer_text;
  bool pattern = false;
  bool software_gl = false;  // Mesa's llvmpipe or softpipe (GL_RENDERER), known after finish_setup()

  bool single = false;  // one CameraView instead of the cab's channels
  std::vector<Eigen::Matrix4d> projections;  // per camera, eye -> clip
  double pixel_rad = 1e-3;                   // angle of one pixel of the finest camera
  std::unique_ptr<RoamTerrain> roam;
  std::unique_ptr<terrain::Heightmap> grid_map;  // the map drawn as a grid (ROAM keeps its own)
  osg::ref_ptr<osg::Geode> terrain_geode;
  const terrain::DeformationLayer* deformation = nullptr;
  std::unique_ptr<RutPatches> ruts;
  void attach_ruts();
  std::unique_ptr<HudLayer> hud;
  std::size_t hud_index = 0;
  FrameTimes times;

  void create_context(int w, int h);
  void build_scene(double near_m, double far_m);
  void add_camera(const std::string& name, int w, int h, const Eigen::Matrix4d& projection);
  void finish_setup();
  // Sets every camera's view (world -> eye) and draws; eye = the viewpoint in the world.
  void draw(const std::vector<Eigen::Matrix4d>& views, const Eigen::Vector3d& eye, const Eigen::Isometry3d& world_from_body);
  void update_terrain_lod(const std::vector<Eigen::Matrix4d>& views, const Eigen::Vector3d& eye);
  void update_ruts(const Eigen::Vector3d& eye, const Eigen::Isometry3d& world_from_body);

  ~Impl() {
    // Release every GL object of the scene and the cameras while this context is current: OSG
    // reuses context ids, and a later renderer must not inherit names of a dead context.
    std::vector<osg::GraphicsContext*> contexts;
    if (windows)
      for (const auto& w : windows->windows) contexts.push_back(w.get());
    else if (window)
      contexts.push_back(window.get());
    for (osg::GraphicsContext* gc : contexts)
      if (gc->valid() && gc->makeCurrent()) {
        osg::State* state = gc->getState();
        if (root) root->releaseGLObjects(state);
        for (auto& cam : cameras) cam->releaseGLObjects(state);
        osg::flushAllDeletedGLObjects(state->getContextID());
        gc->releaseContext();
      }
    hud = nullptr;
    ruts = nullptr;
    roam = nullptr;
    root = nullptr;
    sky = nullptr;
    terrain = nullptr;
    grid_ground = nullptr;
    vehicle = nullptr;
    vehicle_geode = nullptr;
    objects = nullptr;
    object_models.clear();
    lit = nullptr;
    lit_grid = nullptr;
    lit_terrain = nullptr;
    sky_grid = nullptr;
    sky_state = nullptr;
    lit_rut_masked = nullptr;
    lit_rut_shade = nullptr;
    sky_program = nullptr;
    hud_program = nullptr;
    cameras.clear();
    viewer = nullptr;  // closes the window (its remaining GL objects) while the EGL context exists
    window = nullptr;
    destroy_egl_context(egl);
  }
};

void OffscreenRenderer::Impl::create_context(int w, int h) {
  if (windows) {  // the live display's windows, made by the caller on this thread
    window = windows->channels.front().context;
  } else {
    egl = create_egl_context();
    osg::ref_ptr<osg::GraphicsContext::Traits> traits = new osg::GraphicsContext::Traits;
    traits->x = 0;
    traits->y = 0;
    traits->width = w;
    traits->height = h;
    traits->doubleBuffer = false;
    traits->windowDecoration = false;
    window = new EglGraphicsWindow(traits.get(), egl);
  }

  viewer = new osgViewer::Viewer;
  viewer->setThreadingModel(osgViewer::Viewer::SingleThreaded);
  viewer->setKeyEventSetsDone(0);
  viewer->setQuitEventSetsDone(false);
  viewer->getCamera()->setComputeNearFarMode(osg::CullSettings::DO_NOT_COMPUTE_NEAR_FAR);
  viewer->getCamera()->setCullingMode(osg::CullSettings::VIEW_FRUSTUM_CULLING);
}

void OffscreenRenderer::Impl::build_scene(double near_m, double far_m) {
  root = new osg::Group;
  osg::StateSet* rs = root->getOrCreateStateSet();
  const osg::Vec3 sun = vec3(settings.sun_direction) / vec3(settings.sun_direction).length();
  const double density = std::sqrt(-std::log(0.05)) / std::max(settings.visibility_m, 1.0);
  u_eye = new osg::Uniform("u_eye", osg::Vec3(0, 0, 0));
  u_sun_dir = new osg::Uniform("u_sun_dir", sun);
  u_sun_light = new osg::Uniform("u_sun_light", 0.65f);
  u_ambient = new osg::Uniform("u_ambient", 0.35f);
  u_zenith = new osg::Uniform("u_zenith", vec3(settings.sky_zenith));
  u_horizon = new osg::Uniform("u_horizon", vec3(settings.sky_horizon));
  u_fog_color = new osg::Uniform("u_fog_color", vec3(settings.sky_horizon));
  for (osg::Uniform* u : {u_sun_dir.get(), u_sun_light.get(), u_ambient.get(), u_zenith.get(), u_horizon.get(), u_fog_color.get()})
    rs->addUniform(u);
  rs->addUniform(u_eye);
  u_fog_density = new osg::Uniform("u_fog_density", static_cast<float>(density));
  rs->addUniform(u_fog_density);
  rs->addUniform(new osg::Uniform("u_model", osg::Matrixf::identity()));
  rs->addUniform(new osg::Uniform("u_material", 0));
  rs->addUniform(new osg::Uniform("u_extent", osg::Vec4(0, 0, 1, 1)));
  rs->addUniform(new osg::Uniform("u_rut_mask", 1));
  rs->addUniform(new osg::Uniform("u_rut_window", osg::Vec4(0, 0, 1, 0)));
  rs->setMode(GL_DEPTH_TEST, osg::StateAttribute::ON);
  rs->setMode(GL_LIGHTING, osg::StateAttribute::OFF | osg::StateAttribute::PROTECTED);
  lit = make_program("lit.vert", "lit.frag");
  lit_grid = make_program("lit.vert", "lit.frag", "GRID");
  sky_program = make_program("sky.vert", "sky.frag");
  sky_grid = make_program("sky.vert", "sky.frag", "GRID");
  hud_program = make_program("hud.vert", "hud.frag");
  rs->setAttributeAndModes(lit.get());

  sky = new osg::MatrixTransform;
  {
    osg::ref_ptr<osg::Geode> g = new osg::Geode;
    g->addDrawable(make_sky_dome(static_cast<float>(std::max(2.0 * near_m, std::min(0.5 * far_m, 2000.0)))));
    osg::StateSet* ss = g->getOrCreateStateSet();
    ss->setAttributeAndModes(sky_program.get());
    // After the opaque scene (bin 0), before anything blended (10), at the far plane: only the
    // pixels left uncovered are shaded. Rejected: drawing it first under everything (every pixel
    // shaded once for the sky, then again for the ground; with its per-pixel gradient that was
    // ~9 ms of CPU a four-channel 640x360 frame on llvmpipe).
    ss->setRenderBinDetails(5, "RenderBin");
    ss->setAttributeAndModes(new osg::Depth(osg::Depth::LEQUAL, 0.0, 1.0, false));
    sky_state = ss;
    ss->setMode(GL_CULL_FACE, osg::StateAttribute::OFF);
    sky->addChild(g);
    sky->setCullingActive(false);
  }
  root->addChild(sky);
  terrain = new osg::Group;
  root->addChild(terrain);
  vehicle = new osg::MatrixTransform;
  u_vehicle_model = new osg::Uniform("u_model", osg::Matrixf::identity());
  vehicle->getOrCreateStateSet()->addUniform(u_vehicle_model);
  // Back faces culled: the driver inside the body looks out through it, others see it.
  vehicle->getOrCreateStateSet()->setAttributeAndModes(new osg::CullFace(osg::CullFace::BACK));
  root->addChild(vehicle);
  objects = new osg::Group;
  objects->getOrCreateStateSet()->setAttributeAndModes(new osg::CullFace(osg::CullFace::BACK));
  root->addChild(objects);
  root->addChild(wheels.group());
}

// A camera rendering into an FBO read back into an image.
void OffscreenRenderer::Impl::add_camera(const std::string& name, int w, int h, const Eigen::Matrix4d& projection) {
  osg::ref_ptr<osg::Camera> cam = new osg::Camera;
  const ChannelViewport* on_screen = windows ? &windows->channels[cameras.size()] : nullptr;
  if (on_screen) {
    w = on_screen->width;
    h = on_screen->height;
  }
  cam->setGraphicsContext(on_screen ? on_screen->context.get() : window.get());
  cam->setViewport(on_screen ? on_screen->x : 0, on_screen ? on_screen->y : 0, w, h);
  if (!on_screen) cam->setRenderTargetImplementation(osg::Camera::FRAME_BUFFER_OBJECT);
  cam->setReferenceFrame(osg::Transform::ABSOLUTE_RF);
  cam->setComputeNearFarMode(osg::CullSettings::DO_NOT_COMPUTE_NEAR_FAR);
  cam->setClearMask(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
  cam->setClearColor(osg::Vec4(vec3(settings.sky_horizon), 1.0f));
  cam->setProjectionMatrix(to_osg(projection));
  if (!on_screen) {  // an on-screen channel is not read back (images() stay black)
    osg::ref_ptr<osg::Image> image = new osg::Image;
    image->allocateImage(w, h, 1, GL_RGB, GL_UNSIGNED_BYTE);
    cam->attach(osg::Camera::COLOR_BUFFER, image.get());
    cam->attach(osg::Camera::DEPTH_BUFFER, GL_DEPTH_COMPONENT24);
    targets.push_back(image);
  }
  viewer->addSlave(cam.get(), true);
  cameras.push_back(cam);
  projections.push_back(projection);
  ChannelImage ci;
  ci.name = name;
  ci.width = w;
  ci.height = h;
  ci.rgb.resize(static_cast<std::size_t>(w) * h * 3);
  images.push_back(std::move(ci));
}

void OffscreenRenderer::Impl::finish_setup() {
  viewer->setSceneData(root.get());
  viewer->realize();
  if (window->makeCurrent()) {
    const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const std::string name = r ? r : "";
    software_gl = name.find("llvmpipe") != std::string::npos || name.find("softpipe") != std::string::npos;
    window->releaseContext();
  }
}

OffscreenRenderer::OffscreenRenderer(const calibration::CabDef& cab, int width, int height,
                                     const SceneSettings& settings, const WindowTargets* windows)
    : impl_(std::make_unique<Impl>()) {
  if (width < 16 || height < 16 || width > 8192 || height > 8192)
    throw InputError("channel size " + std::to_string(width) + "x" + std::to_string(height) +
                     " is out of range; allowed 16..8192 each way");
  Impl& m = *impl_;
  m.cab = cab;
  m.frusta = calibration::compute_frusta(cab);
  m.width = width;
  m.height = height;
  m.settings = settings;
  if (windows && windows->channels.size() != m.frusta.size())
    throw InputError(std::to_string(windows->channels.size()) + " window viewports for " + std::to_string(m.frusta.size()) + " screens");
  m.windows = windows;
  m.create_context(width, height);
  m.build_scene(cab.near, cab.far);
  set_vehicle_body(VehicleBody{});
  m.pixel_rad = 1e9;
  for (const auto& f : m.frusta) {
    m.add_camera(f.name, width, height, f.projection);
    // The angle of a pixel at the screen's centre: the finest one sets the terrain's error.
    m.pixel_rad = std::min(m.pixel_rad, (f.right - f.left) / f.near / m.images.back().width);
  }
  m.finish_setup();
}

OffscreenRenderer::OffscreenRenderer(const CameraView& view, const SceneSettings& settings, const WindowTargets* windows)
    : impl_(std::make_unique<Impl>()) {
  if (view.width < 16 || view.height < 16 || view.width > 8192 || view.height > 8192)
    throw InputError("view size " + std::to_string(view.width) + "x" + std::to_string(view.height) +
                     " is out of range; allowed 16..8192 each way");
  if (!(view.vertical_fov_deg > 1.0 && view.vertical_fov_deg < 170.0))
    throw InputError("view field of view " + std::to_string(view.vertical_fov_deg) + " deg is out of range; allowed 1..170");
  if (!(view.near_m > 0.0 && view.far_m > view.near_m)) throw InputError("view near/far planes must satisfy 0 < near < far");
  Impl& m = *impl_;
  m.single = true;
  if (windows && windows->channels.size() != 1)
    throw InputError(std::to_string(windows->channels.size()) + " window viewports for one view");
  m.windows = windows;
  m.width = view.width;
  m.height = view.height;
  m.settings = settings;
  m.create_context(view.width, view.height);
  m.build_scene(view.near_m, view.far_m);
  set_vehicle_body(VehicleBody{});
  const double t = view.near_m * std::tan(view.vertical_fov_deg * M_PI / 360.0), r = t * view.width / view.height;
  m.add_camera(view.name, view.width, view.height, calibration::frustum_matrix(-r, r, -t, t, view.near_m, view.far_m));
  m.pixel_rad = 2.0 * t / view.near_m / view.height;
  m.finish_setup();
}

OffscreenRenderer::~OffscreenRenderer() = default;

void OffscreenRenderer::set_terrain(const terrain::Heightmap& hm, const terrain::RgbImage* colors) {
  Impl& m = *impl_;
  m.terrain->removeChildren(0, m.terrain->getNumChildren());
  // The material texture and its extent on the group: the terrain and the ruts' meshes share it.
  m.terrain->setStateSet(new osg::StateSet);
  m.terrain_tris = 0;
  m.ruts = nullptr;
  m.terrain_geode = nullptr;
  if (hm.columns() < 2 || hm.rows() < 2) return;
  m.roam = nullptr;
  m.grid_map = nullptr;
  osg::ref_ptr<osg::Geode> geode;
  if (m.settings.use_roam && RoamTerrain::roam_applicable(hm)) {
    terrain::RoamSettings rs;
    rs.max_triangles = std::max<std::size_t>(2, m.settings.roam_max_triangles);
    rs.max_error_rad = std::max(1e-6, m.settings.terrain_error_px * m.pixel_rad);
    m.roam = std::make_unique<RoamTerrain>(hm, rs);
    geode = m.roam->geode();
  } else {
    geode = grid_geode(hm, m.settings.max_terrain_grid, m.terrain_tris);
    m.grid_map = std::make_unique<terrain::Heightmap>(hm);
  }
  const bool material = colors && colors->width > 0 && colors->height > 0;
  {
    // The terrain's programs for this material: lit.frag's variants.
    const std::string variant = material ? "MATERIAL DETAIL" : "DETAIL";
    m.lit_terrain = make_program("lit.vert", "lit.frag", variant);
    m.lit_rut_masked = make_program("lit.vert", "lit.frag", variant + " RUT_MASK");
    m.lit_rut_shade = make_program("lit.vert", "lit.frag", variant + " RUT_SHADE");
    osg::StateSet* ss = m.terrain->getOrCreateStateSet();
    ss->setAttributeAndModes(m.lit_terrain.get());
    ss->addUniform(new osg::Uniform("u_extent", osg::Vec4(static_cast<float>(hm.x_of(0)), static_cast<float>(hm.y_of(0)),
                                                          static_cast<float>(hm.size_x_m()), static_cast<float>(hm.size_y_m()))));
  }
  if (material) {
    osg::ref_ptr<osg::Image> image = new osg::Image;
    image->allocateImage(colors->width, colors->height, 1, GL_RGB, GL_UNSIGNED_BYTE);
    const std::size_t row_bytes = static_cast<std::size_t>(colors->width) * 3;
    for (int r = 0; r < colors->height; ++r)  // osg rows go up: first row is the south edge
      std::copy_n(&colors->rgb[static_cast<std::size_t>(colors->height - 1 - r) * row_bytes], row_bytes, image->data(0, r));
    osg::ref_ptr<osg::Texture2D> tex = new osg::Texture2D(image);
    tex->setResizeNonPowerOfTwoHint(false);
    tex->setFilter(osg::Texture::MIN_FILTER, osg::Texture::LINEAR_MIPMAP_LINEAR);
    tex->setFilter(osg::Texture::MAG_FILTER, osg::Texture::LINEAR);
    tex->setWrap(osg::Texture::WRAP_S, osg::Texture::CLAMP_TO_EDGE);
    tex->setWrap(osg::Texture::WRAP_T, osg::Texture::CLAMP_TO_EDGE);
    // Anisotropic filtering keeps the far ground sharp at grazing angles, and GPUs do it for next
    // to nothing; llvmpipe's costs 100 ms and more a four-channel frame (measured), so a software
    // renderer filters trilinearly only.
    if (!m.software_gl) tex->setMaxAnisotropy(8.0f);
    osg::StateSet* ss = m.terrain->getOrCreateStateSet();
    ss->setTextureAttribute(0, tex);
  }
  // Its tiles drawn nearest first, after the bodies and objects (bin 0) that stand on it: the
  // early depth test then spares most hidden ground its shading.
  geode->getOrCreateStateSet()->setRenderBinDetails(1, front_to_back_bin());
  m.terrain->addChild(geode);
  m.terrain_geode = geode;
  m.terrain->setNodeMask(m.pattern ? 0u : ~0u);
  m.attach_ruts();
}

void OffscreenRenderer::set_deformation(const terrain::DeformationLayer* layer) {
  impl_->deformation = layer;
  impl_->attach_ruts();
}

void OffscreenRenderer::Impl::attach_ruts() {
  if (ruts) terrain->removeChild(ruts->geode());
  ruts = nullptr;
  if (!terrain_geode) return;
  osg::StateSet* ts = terrain_geode->getOrCreateStateSet();
  ts->removeUniform("u_rut_window");
  ts->removeTextureAttribute(1, osg::StateAttribute::TEXTURE);
  ts->removeAttribute(osg::StateAttribute::PROGRAM);
  if (!deformation) return;
  ruts = std::make_unique<RutPatches>(roam ? roam->heightmap() : *grid_map, *deformation);
  ts->setTextureAttribute(1, ruts->mask());
  ts->addUniform(ruts->window_uniform());
  ruts->geode()->getOrCreateStateSet()->setAttributeAndModes(lit_rut_shade.get());
  terrain->addChild(ruts->geode());
}

void OffscreenRenderer::set_pattern(bool on, double ground_z) {
  Impl& m = *impl_;
  m.pattern = on;
  m.sky_state->setAttributeAndModes(on ? m.sky_grid.get() : m.sky_program.get());
  if (m.grid_ground) {
    m.root->removeChild(m.grid_ground);
    m.grid_ground = nullptr;
  }
  if (on) {
    // A flat square, 2 km a side, in tiles so that the depth and interpolation stay accurate.
    const float half = 1000.0f, tile = 50.0f, z = static_cast<float>(ground_z);
    osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
    for (float y = -half; y < half; y += tile)
      for (float x = -half; x < half; x += tile) {
        v->push_back({x, y, z});
        v->push_back({x + tile, y, z});
        v->push_back({x + tile, y + tile, z});
        v->push_back({x, y, z});
        v->push_back({x + tile, y + tile, z});
        v->push_back({x, y + tile, z});
      }
    osg::ref_ptr<osg::Vec3Array> n = new osg::Vec3Array;
    n->push_back({0, 0, 1});
    osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
    c->push_back({0.2f, 0.2f, 0.2f, 1});
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    g->setVertexArray(v);
    g->setNormalArray(n, osg::Array::BIND_OVERALL);
    g->setColorArray(c, osg::Array::BIND_OVERALL);
    g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, static_cast<int>(v->size())));
    g->setUseDisplayList(false);
    g->setUseVertexBufferObjects(true);
    m.grid_ground = new osg::Geode;
    m.grid_ground->addDrawable(g);
    m.grid_ground->getOrCreateStateSet()->setAttributeAndModes(m.lit_grid.get());
    m.root->addChild(m.grid_ground);
  }
  m.terrain->setNodeMask(on ? 0u : ~0u);
}

void OffscreenRenderer::set_vehicle_body(const VehicleBody& body) {
  Impl& m = *impl_;
  m.body = body;
  m.vehicle->removeChildren(0, m.vehicle->getNumChildren());
  if (!body.visible) return;
  m.vehicle_geode = new osg::Geode;
  m.vehicle_geode->addDrawable(make_box(body.size, body.color));
  m.vehicle->addChild(m.vehicle_geode);
}

void OffscreenRenderer::set_objects(const std::vector<SceneObject>& list) {
  Impl& m = *impl_;
  m.objects->removeChildren(0, m.objects->getNumChildren());
  m.object_models.clear();
  for (const SceneObject& o : list) {
    if (!(o.size_m.allFinite() && o.size_m.minCoeff() > 0.0 && o.size_m.maxCoeff() < 1e3))
      throw InputError("scenario object " + std::to_string(m.object_models.size()) + ": size must be finite, in 0..1000 m");
    osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform;
    osg::ref_ptr<osg::Geode> g = new osg::Geode;
    g->addDrawable(make_object(o));
    t->addChild(g);
    osg::ref_ptr<osg::Uniform> model = new osg::Uniform("u_model", osg::Matrixf::identity());
    t->getOrCreateStateSet()->addUniform(model);
    t->setNodeMask(0u);  // not drawn until posed
    m.objects->addChild(t);
    m.object_models.push_back(model);
  }
}

void OffscreenRenderer::set_object_poses(const std::vector<ObjectPose>& poses) {
  Impl& m = *impl_;
  if (poses.size() != m.object_models.size())
    throw InputError("scenario object poses: " + std::to_string(poses.size()) + " given for " +
                     std::to_string(m.object_models.size()) + " objects");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    auto* t = static_cast<osg::MatrixTransform*>(m.objects->getChild(static_cast<unsigned>(i)));
    const Pose& p = poses[i].pose;
    const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.roll) &&
                        std::isfinite(p.pitch) && std::isfinite(p.yaw);
    t->setNodeMask(poses[i].visible && finite ? ~0u : 0u);
    if (!finite) continue;
    const Eigen::Matrix4d w = world_from_vehicle(p).matrix();
    t->setMatrix(to_osg(w));
    m.object_models[i]->set(to_osgf(w));
  }
}

void OffscreenRenderer::set_wheels(const std::vector<WheelDef>& wheels) { impl_->wheels.set(wheels); }
void OffscreenRenderer::set_wheel_poses(const std::vector<WheelPose>& poses) { impl_->wheels.set_poses(poses); }

namespace {
double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

// The six planes (inside: n.p + d >= 0) of clip = m * p: -w <= x, y, z <= w (Gribb & Hartmann).
terrain::Frustum frustum_planes(const Eigen::Matrix4d& m) {
  terrain::Frustum f;
  for (int k = 0; k < 3; ++k)
    for (int sign = 0; sign < 2; ++sign) {
      const Eigen::Vector4d row = m.row(3) + (sign ? -1.0 : 1.0) * m.row(k);
      terrain::Plane& p = f.planes[2 * k + sign];
      p.n[0] = row[0];
      p.n[1] = row[1];
      p.n[2] = row[2];
      p.d = row[3];
    }
  return f;
}
}  // namespace

void OffscreenRenderer::Impl::update_terrain_lod(const std::vector<Eigen::Matrix4d>& views, const Eigen::Vector3d& eye) {
  if (!roam || pattern) return;
  terrain::RoamView view;
  view.eye = {eye.x(), eye.y(), eye.z()};
  for (std::size_t i = 0; i < views.size(); ++i) view.frusta.push_back(frustum_planes(projections[i] * views[i]));
  roam->update(view);
  terrain_tris = roam->triangles();
}

void OffscreenRenderer::Impl::update_ruts(const Eigen::Vector3d& eye, const Eigen::Isometry3d& world_from_body) {
  if (!ruts || pattern) return;
  // The circle the wheels stay in: the body's centre and half diagonal, and a metre for tyres
  // outside the body box.
  const Eigen::Vector3d centre = world_from_body * body.center;
  const double radius = 0.5 * std::hypot(body.size.x(), body.size.y()) + 1.0;
  ruts->update(eye, centre.head<2>(), radius);
  // The terrain's program that cuts the ruts out, only while there are ruts to cut out.
  osg::StateSet* ts = terrain_geode->getOrCreateStateSet();
  const bool masked = ruts->tiles_drawn() > 0;
  if (masked != (ts->getAttribute(osg::StateAttribute::PROGRAM) != nullptr)) {
    if (masked)
      ts->setAttributeAndModes(lit_rut_masked.get());
    else
      ts->removeAttribute(osg::StateAttribute::PROGRAM);
  }
}

void OffscreenRenderer::Impl::draw(const std::vector<Eigen::Matrix4d>& views, const Eigen::Vector3d& eye,
                                   const Eigen::Isometry3d& world_from_body) {
  auto t0 = std::chrono::steady_clock::now();
  update_terrain_lod(views, eye);
  update_ruts(eye, world_from_body);
  times.lod_ms = ms_since(t0);
  for (std::size_t i = 0; i < cameras.size(); ++i) cameras[i]->setViewMatrix(to_osg(views[i]));
  sky->setMatrix(osg::Matrixd::translate(eye.x(), eye.y(), eye.z()));
  u_eye->set(osg::Vec3(static_cast<float>(eye.x()), static_cast<float>(eye.y()), static_cast<float>(eye.z())));
  Eigen::Isometry3d box = world_from_body;
  box.translate(body.center);
  vehicle->setMatrix(to_osg(box.matrix()));
  u_vehicle_model->set(to_osgf(box.matrix()));
  vehicle->setNodeMask(body.visible && !pattern ? ~0u : 0u);
  wheels.place(world_from_body, !pattern);
  objects->setNodeMask(pattern ? 0u : ~0u);

  t0 = std::chrono::steady_clock::now();
  viewer->frame();
  times.frame_ms = ms_since(t0);

  if (renderer_text.empty() && window->makeCurrent()) {
    const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    renderer_text = std::string(r ? r : "?") + " | " + (v ? v : "?") + (windows ? std::string(" | GLX window") : " | EGL " + egl.platform);
    window->releaseContext();
  }
  t0 = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < targets.size(); ++i) {
    const osg::Image& src = *targets[i];
    const int w = images[i].width, h = images[i].height;
    const std::size_t row_bytes = static_cast<std::size_t>(w) * 3;
    for (int r = 0; r < h; ++r)  // GL rows go up; ours go down
      std::copy_n(src.data(0, h - 1 - r), row_bytes, &images[i].rgb[r * row_bytes]);
  }
  times.copy_ms = ms_since(t0);
}

void OffscreenRenderer::render(const Eigen::Isometry3d& world_from_cab, const Eigen::Isometry3d& world_from_body) {
  Impl& m = *impl_;
  if (m.single) throw InputError("this renderer has one camera: use render_camera()");
  const Eigen::Matrix4d cab_from_world = world_from_cab.inverse().matrix();
  std::vector<Eigen::Matrix4d> views;
  for (const auto& f : m.frusta) views.push_back(f.view * cab_from_world);
  m.draw(views, world_from_cab * m.cab.eye, world_from_body);
}

void OffscreenRenderer::render_camera(const Eigen::Isometry3d& world_from_camera, const Eigen::Isometry3d& world_from_body) {
  Impl& m = *impl_;
  if (!m.single) throw InputError("this renderer draws the cab's channels: use render() or render_vehicle()");
  // Camera frame (x forward, y left, z up) to OpenGL eye coordinates (x right, y up, z back).
  Eigen::Matrix4d gl_from_camera;
  gl_from_camera << 0, -1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 0, 0, 0, 0, 1;
  m.draw({gl_from_camera * world_from_camera.inverse().matrix()}, world_from_camera.translation(), world_from_body);
}

void OffscreenRenderer::set_hud(bool on, const HudSettings& settings) {
  Impl& m = *impl_;
  if (m.hud) m.cameras[m.hud_index]->removeChild(m.hud->camera());
  m.hud = nullptr;
  if (!on) return;
  m.hud_index = 0;
  for (std::size_t i = 1; i < m.frusta.size(); ++i)
    if (std::abs(m.frusta[i].heading_deg) < std::abs(m.frusta[m.hud_index].heading_deg) - 1e-9) m.hud_index = i;
  const ChannelImage& img = m.images[m.hud_index];
  m.hud = std::make_unique<HudLayer>(static_cast<double>(img.width) / img.height, settings, m.hud_program.get());
  // A child of that channel's camera only (the scene is the camera's other child).
  m.cameras[m.hud_index]->addChild(m.hud->camera());
}

void OffscreenRenderer::set_instruments(const Instruments& instruments) {
  if (impl_->hud) impl_->hud->set(instruments);
}

void OffscreenRenderer::set_visibility(double visibility_m) {
  // lit.frag's fog is exp(-(density d)^2): 5 % contrast at d = visibility.
  const double v = std::isfinite(visibility_m) ? std::max(visibility_m, 1.0) : 1.0;
  impl_->u_fog_density->set(static_cast<float>(std::sqrt(-std::log(0.05)) / v));
}

namespace {
osg::Vec3 mixed(const osg::Vec3& a, const osg::Vec3& b, double t) { return a * static_cast<float>(1.0 - t) + b * static_cast<float>(t); }
}  // namespace

void OffscreenRenderer::set_time_of_day(double hours) {
  Impl& m = *impl_;
  const double h = std::isfinite(hours) ? std::fmod(std::fmod(hours, 24.0) + 24.0, 24.0) : 12.0;
  if (h == m.time_of_day_h) return;
  m.time_of_day_h = h;
  const Eigen::Vector3d s = sun_direction(h, m.settings.latitude_deg, m.settings.solar_declination_deg);
  const osg::Vec3 sun(static_cast<float>(s.x()), static_cast<float>(s.y()), static_cast<float>(s.z()));
  const double elevation_sin = sun.z();
  // Day: 1 with the sun 9 degrees up or more, 0 at the end of civil twilight (6 degrees down).
  const double day = std::clamp((elevation_sin + 0.10) / 0.26, 0.0, 1.0);
  // Direct light only while the sun is above the horizon, reddened and weak when it is low.
  const double direct = std::clamp(elevation_sin / 0.15, 0.0, 1.0);
  const double low_sun = day * (1.0 - std::clamp(elevation_sin / 0.25, 0.0, 1.0));  // sunrise, sunset
  m.u_sun_dir->set(sun);
  m.u_sun_light->set(static_cast<float>(0.65 * direct));
  m.u_ambient->set(static_cast<float>(0.03 + 0.32 * day));
  const osg::Vec3 night_zenith(0.005f, 0.008f, 0.025f), night_horizon(0.02f, 0.025f, 0.045f), dusk(0.85f, 0.45f, 0.25f);
  const osg::Vec3 zenith = mixed(night_zenith, vec3(m.settings.sky_zenith), day);
  const osg::Vec3 horizon = mixed(mixed(night_horizon, vec3(m.settings.sky_horizon), day), dusk, 0.6 * low_sun);
  m.u_zenith->set(zenith);
  m.u_horizon->set(horizon);
  m.u_fog_color->set(horizon);  // fog takes the horizon's colour, as by day
  for (auto& cam : m.cameras) cam->setClearColor(osg::Vec4(horizon, 1.0f));
}

std::size_t OffscreenRenderer::hud_channel() const { return impl_->hud_index; }
bool OffscreenRenderer::terrain_from_roam() const { return impl_->roam != nullptr; }
OffscreenRenderer::FrameTimes OffscreenRenderer::last_frame_times() const { return impl_->times; }

void OffscreenRenderer::render_vehicle(const Pose& pose, const Eigen::Vector3d& eye_offset) {
  const Eigen::Isometry3d wv = world_from_vehicle(pose);
  Eigen::Isometry3d vehicle_from_cab = Eigen::Isometry3d::Identity();
  vehicle_from_cab.translate(eye_offset - impl_->cab.eye);  // cab axes are the vehicle's
  render(wv * vehicle_from_cab, wv);
}

const std::vector<ChannelImage>& OffscreenRenderer::images() const { return impl_->images; }
const std::vector<calibration::ScreenFrustum>& OffscreenRenderer::frusta() const { return impl_->frusta; }
std::string OffscreenRenderer::gl_renderer() const { return impl_->renderer_text; }
std::size_t OffscreenRenderer::terrain_triangles() const { return impl_->terrain_tris; }
std::size_t OffscreenRenderer::rut_triangles() const { return impl_->ruts ? impl_->ruts->triangles() : 0; }

ChannelImage OffscreenRenderer::mosaic() const {
  const auto& imgs = impl_->images;
  ChannelImage out;
  out.name = "mosaic";
  out.width = imgs[0].width * static_cast<int>(imgs.size());
  out.height = imgs[0].height;
  out.rgb.resize(static_cast<std::size_t>(out.width) * out.height * 3);
  const std::size_t row_bytes = static_cast<std::size_t>(imgs[0].width) * 3;
  for (std::size_t i = 0; i < imgs.size(); ++i)
    for (int r = 0; r < out.height; ++r)
      std::copy_n(&imgs[i].rgb[r * row_bytes], row_bytes, &out.rgb[(static_cast<std::size_t>(r) * out.width) * 3 + i * row_bytes]);
  return out;
}

void write_png(const std::filesystem::path& file, const ChannelImage& image) {
  terrain::RgbImage out;
  out.width = image.width;
  out.height = image.height;
  out.rgb = image.rgb;
  terrain::write_rgb_png(file, out);
}

}  // namespace cabsim::render
