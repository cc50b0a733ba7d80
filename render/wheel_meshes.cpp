#include "render/wheel_meshes.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <osg/CullFace>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/MatrixTransform>

#include "render/channel_renderer.hpp"
#include "sim/core/error.hpp"

namespace cabsim::render {

namespace {

constexpr double kPi = 3.14159265358979323846;
// Slices round the wheel; five spokes of three slices each with five-slice gaps between them.
constexpr int kSlices = 40, kSpokes = 5, kSpokeSlices = 3;
const osg::Vec4 kTread(0.06f, 0.06f, 0.06f, 1), kTreadGroove(0.03f, 0.03f, 0.03f, 1);
const osg::Vec4 kSidewall(0.11f, 0.11f, 0.11f, 1);
const osg::Vec4 kRimLip(0.72f, 0.72f, 0.70f, 1), kSpoke(0.66f, 0.66f, 0.64f, 1), kHub(0.80f, 0.80f, 0.78f, 1);
const osg::Vec4 kGap(0.03f, 0.03f, 0.035f, 1);  // the dark inside of the wheel seen between the spokes

// Triangles with one normal and one colour each, wound counter-clockwise seen from the side the
// normal points to (back faces are culled).
struct Mesh {
  osg::ref_ptr<osg::Vec3Array> v = new osg::Vec3Array;
  osg::ref_ptr<osg::Vec3Array> n = new osg::Vec3Array;
  osg::ref_ptr<osg::Vec4Array> c = new osg::Vec4Array;
  void tri(osg::Vec3 a, osg::Vec3 b, osg::Vec3 d, const osg::Vec3& na, const osg::Vec3& nb, const osg::Vec3& nd,
           const osg::Vec4& colour) {
    osg::Vec3 ma = na, mb = nb, md = nd;
    if (((b - a) ^ (d - a)) * (na + nb + nd) < 0) {
      std::swap(b, d);
      std::swap(mb, md);
    }
    for (auto [p, q] : {std::pair{a, ma}, {b, mb}, {d, md}}) {
      v->push_back(p);
      n->push_back(q);
      c->push_back(colour);
    }
  }
  void quad(const osg::Vec3& a, const osg::Vec3& b, const osg::Vec3& d, const osg::Vec3& e, const osg::Vec3& normal,
            const osg::Vec4& colour) {
    tri(a, b, d, normal, normal, normal, colour);
    tri(a, d, e, normal, normal, normal, colour);
  }
};

// A point at angle a round the axle (from +x toward +z), distance radius from it, at y.
osg::Vec3 at(double a, double radius, double y) {
  return {static_cast<float>(radius * std::cos(a)), static_cast<float>(y), static_cast<float>(radius * std::sin(a))};
}
osg::Vec3 radial(double a) { return {static_cast<float>(std::cos(a)), 0.0f, static_cast<float>(std::sin(a))}; }

double rim_radius(const WheelDef& d) { return d.rim_radius_m > 0.0 ? d.rim_radius_m : 0.6 * d.radius_m; }

// One face of the wheel at y = side * width / 2: sidewall, rim lip, spokes and gaps, hub.
void add_face(Mesh& m, const WheelDef& d, double side) {
  const double y = side * 0.5 * d.width_m, r = d.radius_m, rim = rim_radius(d);
  const osg::Vec3 normal(0.0f, static_cast<float>(side), 0.0f);
  const double lip = 0.88 * rim, hub = 0.30 * rim;
  for (int k = 0; k < kSlices; ++k) {
    const double a0 = 2 * kPi * k / kSlices, a1 = 2 * kPi * (k + 1) / kSlices;
    auto ring = [&](double inner, double outer, const osg::Vec4& colour) {
      m.quad(at(a0, inner, y), at(a1, inner, y), at(a1, outer, y), at(a0, outer, y), normal, colour);
    };
    ring(rim, r, kSidewall);
    ring(lip, rim, kRimLip);
    const bool spoke = k % (kSlices / kSpokes) < kSpokeSlices;
    ring(hub, lip, spoke ? kSpoke : kGap);
    m.tri(osg::Vec3(0.0f, static_cast<float>(y), 0.0f), at(a0, hub, y), at(a1, hub, y), normal, normal, normal, kHub);
  }
}

osg::ref_ptr<osg::Geometry> make_wheel_mesh(const WheelDef& d) {
  Mesh m;
  const double hw = 0.5 * d.width_m;
  for (int k = 0; k < kSlices; ++k) {
    const double a0 = 2 * kPi * k / kSlices, a1 = 2 * kPi * (k + 1) / kSlices;
    const osg::Vec3 n0 = radial(a0), n1 = radial(a1);
    // Tread blocks with grooves between them: the tread's own pattern turns with the wheel.
    const osg::Vec4& colour = k % 2 ? kTreadGroove : kTread;
    m.tri(at(a0, d.radius_m, -hw), at(a1, d.radius_m, -hw), at(a1, d.radius_m, hw), n0, n1, n1, colour);
    m.tri(at(a0, d.radius_m, -hw), at(a1, d.radius_m, hw), at(a0, d.radius_m, hw), n0, n1, n0, colour);
  }
  add_face(m, d, 1.0);
  add_face(m, d, -1.0);
  osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
  g->setVertexArray(m.v);
  g->setNormalArray(m.n, osg::Array::BIND_PER_VERTEX);
  g->setColorArray(m.c, osg::Array::BIND_PER_VERTEX);
  g->addPrimitiveSet(new osg::DrawArrays(GL_TRIANGLES, 0, static_cast<int>(m.v->size())));
  g->setUseVertexBufferObjects(true);
  g->setUseDisplayList(false);
  return g;
}

bool same_shape(const WheelDef& a, const WheelDef& b) {
  return a.radius_m == b.radius_m && a.width_m == b.width_m && rim_radius(a) == rim_radius(b);
}

void check(const WheelDef& d, std::size_t index) {
  const std::string name = "wheel " + std::to_string(index) + ": ";
  auto in_range = [](double v) { return std::isfinite(v) && v >= 0.05 && v <= 3.0; };
  if (!in_range(d.radius_m) || !in_range(d.width_m))
    throw InputError(name + "radius_m and width_m must be finite, in 0.05..3 m");
  if (!(std::isfinite(d.rim_radius_m) && d.rim_radius_m >= 0.0 && d.rim_radius_m < d.radius_m))
    throw InputError(name + "rim_radius_m must be finite, in 0..radius_m (0: 0.6 radius_m)");
  if (!(d.center_m.allFinite() && std::isfinite(d.ride_compression_m)))
    throw InputError(name + "center_m and ride_compression_m must be finite");
}

}  // namespace

WheelPose ride_pose(const WheelDef& def) {
  WheelPose p;
  p.compression_m = def.ride_compression_m;
  return p;
}

Eigen::Isometry3d vehicle_from_wheel(const WheelDef& def, const WheelPose& pose) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(def.center_m + Eigen::Vector3d(0.0, 0.0, pose.compression_m - def.ride_compression_m));
  t.rotate(Eigen::AngleAxisd(pose.steer_rad, Eigen::Vector3d::UnitZ()));
  // About +y: the top of the wheel (+z) turns toward +x, forward, as a wheel rolling forward.
  t.rotate(Eigen::AngleAxisd(pose.spin_rad, Eigen::Vector3d::UnitY()));
  return t;
}

void raise_body_above_wheels(VehicleBody& body, const std::vector<WheelDef>& wheels) {
  if (wheels.empty()) return;
  double bottom = -1e9;
  for (const WheelDef& w : wheels) bottom = std::max(bottom, w.center_m.z() + 0.3 * w.radius_m);
  const double top = body.center.z() + 0.5 * body.size.z();
  const double old_bottom = body.center.z() - 0.5 * body.size.z();
  if (bottom <= old_bottom) return;
  const double new_top = std::max(top, bottom + 0.2);
  body.center.z() = 0.5 * (bottom + new_top);
  body.size.z() = new_top - bottom;
}

struct WheelSet::Impl {
  osg::ref_ptr<osg::Group> group = new osg::Group;
  std::vector<WheelDef> defs;
  std::vector<WheelPose> poses;
  std::vector<osg::ref_ptr<osg::MatrixTransform>> transforms;
  std::vector<osg::ref_ptr<osg::Uniform>> models;  // u_model of lit.vert: world lighting and fog
  std::vector<osg::ref_ptr<osg::Geode>> meshes;     // per wheel; wheels of one size share one
  void build(const std::vector<WheelDef>& wheels, const std::vector<osg::ref_ptr<osg::Geode>>& shared);
};

WheelSet::WheelSet() : impl_(std::make_unique<Impl>()) {
  // The wheels are closed solids: their inside is never seen.
  impl_->group->getOrCreateStateSet()->setAttributeAndModes(new osg::CullFace(osg::CullFace::BACK));
}
WheelSet::~WheelSet() = default;

osg::Group* WheelSet::group() const { return impl_->group.get(); }
std::size_t WheelSet::size() const { return impl_->defs.size(); }

void WheelSet::set(const std::vector<WheelDef>& wheels) {
  for (std::size_t i = 0; i < wheels.size(); ++i) check(wheels[i], i);
  std::vector<osg::ref_ptr<osg::Geode>> meshes;
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    if (i == 0 || !same_shape(wheels[i], wheels[i - 1])) {  // one mesh for every wheel of the same size
      meshes.push_back(new osg::Geode);
      meshes.back()->addDrawable(make_wheel_mesh(wheels[i]));
    } else {
      meshes.push_back(meshes.back());
    }
  }
  impl_->build(wheels, meshes);
}

void WheelSet::set(const std::vector<WheelDef>& wheels, const WheelSet& meshes) {
  if (meshes.impl_->meshes.size() != wheels.size())
    throw InputError("wheel meshes: " + std::to_string(meshes.impl_->meshes.size()) + " built for " +
                     std::to_string(wheels.size()) + " wheels");
  impl_->build(wheels, meshes.impl_->meshes);
}

void WheelSet::Impl::build(const std::vector<WheelDef>& wheels, const std::vector<osg::ref_ptr<osg::Geode>>& shared) {
  group->removeChildren(0, group->getNumChildren());
  defs = wheels;
  meshes = shared;
  poses.clear();
  transforms.clear();
  models.clear();
  for (std::size_t i = 0; i < wheels.size(); ++i) {
    osg::ref_ptr<osg::MatrixTransform> t = new osg::MatrixTransform;
    t->addChild(meshes[i]);
    osg::ref_ptr<osg::Uniform> model = new osg::Uniform("u_model", osg::Matrixf::identity());
    t->getOrCreateStateSet()->addUniform(model);
    group->addChild(t);
    transforms.push_back(t);
    models.push_back(model);
    poses.push_back(ride_pose(wheels[i]));
  }
}

void WheelSet::set_poses(const std::vector<WheelPose>& poses) {
  Impl& m = *impl_;
  if (poses.size() != m.defs.size())
    throw InputError("wheel poses: " + std::to_string(poses.size()) + " given for " + std::to_string(m.defs.size()) +
                     " wheels");
  for (std::size_t i = 0; i < poses.size(); ++i) {
    const WheelPose& p = poses[i];
    if (std::isfinite(p.steer_rad) && std::isfinite(p.spin_rad) && std::isfinite(p.compression_m)) m.poses[i] = p;
  }
}

void WheelSet::place(const Eigen::Isometry3d& world_from_vehicle, bool visible) {
  Impl& m = *impl_;
  m.group->setNodeMask(visible && !m.defs.empty() ? ~0u : 0u);
  if (!visible) return;
  for (std::size_t i = 0; i < m.defs.size(); ++i) {
    // Eigen stores column-major: read row by row that is the transpose OSG's row vectors need.
    const Eigen::Matrix4d w = (world_from_vehicle * vehicle_from_wheel(m.defs[i], m.poses[i])).matrix();
    const osg::Matrixd placed(w.data());
    m.transforms[i]->setMatrix(placed);
    m.models[i]->set(osg::Matrixf(placed));
  }
}

}  // namespace cabsim::render
