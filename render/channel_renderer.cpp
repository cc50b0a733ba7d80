#include "render/channel_renderer.hpp"

#include <algorithm>
#include <cmath>

#include <osg/Texture2D>

#include "render/channel_renderer_impl.hpp"
#include "render/scene_geometry.hpp"
#include "sim/core/error.hpp"

namespace cabsim::render {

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

ChannelRenderer::ChannelRenderer(const calibration::CabDef& cab, int width, int height,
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

ChannelRenderer::ChannelRenderer(const CameraView& view, const SceneSettings& settings, const WindowTargets* windows)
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

ChannelRenderer::~ChannelRenderer() = default;

void ChannelRenderer::set_terrain(const terrain::Heightmap& hm, const terrain::RgbImage* colors) {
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

void ChannelRenderer::set_deformation(const terrain::DeformationLayer* layer) {
  impl_->deformation = layer;
  impl_->attach_ruts();
}

void ChannelRenderer::set_pattern(bool on, double ground_z) {
  Impl& m = *impl_;
  m.pattern = on;
  m.sky_state->setAttributeAndModes(on ? m.sky_grid.get() : m.sky_program.get());
  if (m.grid_ground) {
    m.root->removeChild(m.grid_ground);
    m.grid_ground = nullptr;
  }
  if (on) {
    m.grid_ground = new osg::Geode;
    m.grid_ground->addDrawable(pattern_ground(ground_z));
    m.grid_ground->getOrCreateStateSet()->setAttributeAndModes(m.lit_grid.get());
    m.root->addChild(m.grid_ground);
  }
  m.terrain->setNodeMask(on ? 0u : ~0u);
}

void ChannelRenderer::set_vehicle_body(const VehicleBody& body) {
  Impl& m = *impl_;
  m.body = body;
  m.vehicle->removeChildren(0, m.vehicle->getNumChildren());
  if (!body.visible) return;
  m.vehicle_geode = new osg::Geode;
  m.vehicle_geode->addDrawable(make_box(body.size, body.color));
  m.vehicle->addChild(m.vehicle_geode);
}

void ChannelRenderer::set_objects(const std::vector<SceneObject>& list) {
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

void ChannelRenderer::set_object_poses(const std::vector<ObjectPose>& poses) {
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

VehicleModel unknown_vehicle_model() {
  VehicleModel m;
  m.body.center = Eigen::Vector3d(0.0, 0.0, 0.4);
  m.body.size = Eigen::Vector3d(4.6, 2.1, 1.2);
  return m;
}

// A remote vehicle's nodes: its body box and wheels as the own vehicle's are drawn, sharing its
// kind's meshes (built here for the kind's first vehicle).
ChannelRenderer::Impl::RemoteNode ChannelRenderer::Impl::make_remote_node(const std::vector<VehicleModel>& models,
                                                                          std::size_t kind) {
  if (remote_kinds.size() <= kind) remote_kinds.resize(kind + 1);
  if (!remote_kinds[kind]) {
    auto k = std::make_unique<RemoteKind>();
    const VehicleModel& model = models[kind];
    if (model.body.visible) {
      k->body = new osg::Geode;
      k->body->addDrawable(make_box(model.body.size, model.body.color));
      // Stale: its colour's brightness in grey, so it reads as the same vehicle out of touch.
      const auto& c = model.body.color;
      const float grey = 0.3f + 0.5f * (0.30f * c[0] + 0.59f * c[1] + 0.11f * c[2]);
      k->grey_body = new osg::Geode;
      k->grey_body->addDrawable(make_box(model.body.size, {grey, grey, grey}));
    }
    k->wheel_meshes.set(model.wheels);
    remote_kinds[kind] = std::move(k);
  }
  const RemoteKind& k = *remote_kinds[kind];
  RemoteNode n;
  n.kind = kind;
  n.root = new osg::Group;
  n.root->setNodeMask(0u);  // not drawn until posed
  n.body = new osg::MatrixTransform;
  n.body_model = new osg::Uniform("u_model", osg::Matrixf::identity());
  n.body->getOrCreateStateSet()->addUniform(n.body_model);
  if (k.body) n.body->addChild(k.body);
  n.root->addChild(n.body);
  n.wheels = std::make_unique<WheelSet>();
  n.wheels->set(models[kind].wheels, k.wheel_meshes);
  n.root->addChild(n.wheels->group());
  return n;
}

void ChannelRenderer::set_remote_vehicles(const std::vector<VehicleModel>& models, const std::vector<RemotePose>& remotes) {
  Impl& m = *impl_;
  for (std::size_t i = 0; i < remotes.size(); ++i) {
    const RemotePose& r = remotes[i];
    if (r.kind >= models.size())
      throw InputError("remote vehicle " + std::to_string(i) + ": kind " + std::to_string(r.kind) + " is out of range; allowed 0.." +
                       std::to_string(models.size()) + " (exclusive)");
    if (r.wheels.size() != models[r.kind].wheels.size())
      throw InputError("remote vehicle " + std::to_string(i) + ": " + std::to_string(r.wheels.size()) + " wheel poses given for " +
                       std::to_string(models[r.kind].wheels.size()) + " wheels");
  }
  for (std::size_t i = 0; i < remotes.size(); ++i) {
    if (i < m.remote_nodes.size() && m.remote_nodes[i].kind == remotes[i].kind) continue;
    Impl::RemoteNode node = m.make_remote_node(models, remotes[i].kind);
    if (i < m.remote_nodes.size()) {
      m.remotes->replaceChild(m.remote_nodes[i].root, node.root);
      m.remote_nodes[i] = std::move(node);
    } else {
      m.remotes->addChild(node.root);
      m.remote_nodes.push_back(std::move(node));
    }
  }
  m.remotes_drawn = 0;
  for (std::size_t i = 0; i < m.remote_nodes.size(); ++i) {
    Impl::RemoteNode& node = m.remote_nodes[i];
    const Pose& p = i < remotes.size() ? remotes[i].pose : Pose{};
    const bool finite = std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z) && std::isfinite(p.roll) &&
                        std::isfinite(p.pitch) && std::isfinite(p.yaw);
    const bool drawn = i < remotes.size() && !remotes[i].gone && finite;
    node.root->setNodeMask(drawn ? ~0u : 0u);
    if (!drawn) continue;
    ++m.remotes_drawn;
    const Impl::RemoteKind& kind = *m.remote_kinds[node.kind];
    if (kind.body && node.grey != remotes[i].stale) {
      node.grey = remotes[i].stale;
      node.body->replaceChild(node.grey ? kind.body : kind.grey_body, node.grey ? kind.grey_body : kind.body);
    }
    const Eigen::Isometry3d wv = world_from_vehicle(p);
    Eigen::Isometry3d box = wv;
    box.translate(models[node.kind].body.center);
    node.body->setMatrix(to_osg(box.matrix()));
    node.body_model->set(to_osgf(box.matrix()));
    node.wheels->set_poses(remotes[i].wheels);
    node.wheels->place(wv, true);
  }
}

std::size_t ChannelRenderer::remote_vehicles_drawn() const { return impl_->remotes_drawn; }

void ChannelRenderer::set_wheels(const std::vector<WheelDef>& wheels) { impl_->wheels.set(wheels); }
void ChannelRenderer::set_wheel_poses(const std::vector<WheelPose>& poses) { impl_->wheels.set_poses(poses); }

void ChannelRenderer::render(const Eigen::Isometry3d& world_from_cab, const Eigen::Isometry3d& world_from_body) {
  Impl& m = *impl_;
  if (m.single) throw InputError("this renderer has one camera: use render_camera()");
  const Eigen::Matrix4d cab_from_world = world_from_cab.inverse().matrix();
  std::vector<Eigen::Matrix4d> views;
  for (const auto& f : m.frusta) views.push_back(f.view * cab_from_world);
  m.draw(views, world_from_cab * m.cab.eye, world_from_body);
}

void ChannelRenderer::render_camera(const Eigen::Isometry3d& world_from_camera, const Eigen::Isometry3d& world_from_body) {
  Impl& m = *impl_;
  if (!m.single) throw InputError("this renderer draws the cab's channels: use render() or render_vehicle()");
  // Camera frame (x forward, y left, z up) to OpenGL eye coordinates (x right, y up, z back).
  Eigen::Matrix4d gl_from_camera;
  gl_from_camera << 0, -1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 0, 0, 0, 0, 1;
  m.draw({gl_from_camera * world_from_camera.inverse().matrix()}, world_from_camera.translation(), world_from_body);
}

void ChannelRenderer::set_hud(bool on, const HudSettings& settings) {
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

void ChannelRenderer::set_instruments(const Instruments& instruments) {
  if (impl_->hud) impl_->hud->set(instruments);
}

void ChannelRenderer::set_visibility(double visibility_m) {
  // lit.frag's fog is exp(-(density d)^2): 5 % contrast at d = visibility.
  const double v = std::isfinite(visibility_m) ? std::max(visibility_m, 1.0) : 1.0;
  impl_->u_fog_density->set(static_cast<float>(std::sqrt(-std::log(0.05)) / v));
}

namespace {
osg::Vec3 mixed(const osg::Vec3& a, const osg::Vec3& b, double t) { return a * static_cast<float>(1.0 - t) + b * static_cast<float>(t); }
}  // namespace

void ChannelRenderer::set_time_of_day(double hours) {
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

std::size_t ChannelRenderer::hud_channel() const { return impl_->hud_index; }
bool ChannelRenderer::terrain_from_roam() const { return impl_->roam != nullptr; }
ChannelRenderer::FrameTimes ChannelRenderer::last_frame_times() const { return impl_->times; }

void ChannelRenderer::render_vehicle(const Pose& pose, const Eigen::Vector3d& eye_offset) {
  const Eigen::Isometry3d wv = world_from_vehicle(pose);
  Eigen::Isometry3d vehicle_from_cab = Eigen::Isometry3d::Identity();
  vehicle_from_cab.translate(eye_offset - impl_->cab.eye);  // cab axes are the vehicle's
  render(wv * vehicle_from_cab, wv);
}

const std::vector<ChannelImage>& ChannelRenderer::images() const { return impl_->images; }
const std::vector<calibration::ScreenFrustum>& ChannelRenderer::frusta() const { return impl_->frusta; }
std::string ChannelRenderer::gl_renderer() const { return impl_->renderer_text; }
std::size_t ChannelRenderer::terrain_triangles() const { return impl_->terrain_tris; }
std::size_t ChannelRenderer::rut_triangles() const { return impl_->ruts ? impl_->ruts->triangles() : 0; }

ChannelImage ChannelRenderer::mosaic() const {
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
