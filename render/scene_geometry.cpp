#include "render/scene_geometry.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include <osg/CullFace>
#include <osgUtil/RenderBin>

#include "sim/core/error.hpp"
#include "sim/core/paths.hpp"

namespace cabsim::render {

namespace {

std::string read_shader(const std::string& name) {
  const std::string path = (data_root() / "shaders" / name).string();
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RuntimeFailure("cannot read shader " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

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

// `defines` (names separated by spaces, or empty) are defined in both shaders, on the line after
// their #version.
osg::ref_ptr<osg::Program> make_program(const std::string& vert, const std::string& frag, const std::string& defines) {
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

namespace {
// Triangles in one colour, drawn from a vertex buffer: a normal per vertex, or one for all.
osg::ref_ptr<osg::Geometry> one_colour_triangles(osg::Vec3Array* v, osg::Vec3Array* n, const std::array<float, 3>& color) {
  osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
  c->push_back(osg::Vec4(color[0], color[1], color[2], 1.0f));
  osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
  g->setVertexArray(v);
  g->setNormalArray(n, n->size() == 1 ? osg::Array::BIND_OVERALL : osg::Array::BIND_PER_VERTEX);
  g->setColorArray(c, osg::Array::BIND_OVERALL);
  g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, static_cast<int>(v->size())));
  g->setUseVertexBufferObjects(true);
  g->setUseDisplayList(false);
  return g;
}
}  // namespace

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

namespace {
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
}  // namespace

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

// The pattern mode's ground: a flat square, 2 km a side, at height z, in tiles so that the depth
// and interpolation stay accurate.
osg::ref_ptr<osg::Geometry> pattern_ground(double ground_z) {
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
  return one_colour_triangles(v, n, {0.2f, 0.2f, 0.2f});
}

}  // namespace cabsim::render
