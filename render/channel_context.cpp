// The channel renderer's GL side: the context (EGL, or the live display's windows), the scene
// graph's fixed parts, one camera per channel, and the drawing of a frame.
#include <algorithm>
#include <chrono>
#include <cmath>

#include <osg/CullFace>
#include <osg/Depth>
#include <osg/GLObjects>
#include <osg/Geode>

#include "render/channel_renderer_impl.hpp"
#include "render/scene_geometry.hpp"

namespace cabsim::render {

ChannelRenderer::Impl::~Impl() {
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
  remote_nodes.clear();
  remote_kinds.clear();
  remotes = nullptr;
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

void ChannelRenderer::Impl::create_context(int w, int h) {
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

void ChannelRenderer::Impl::build_scene(double near_m, double far_m) {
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
  remotes = new osg::Group;
  remotes->getOrCreateStateSet()->setAttributeAndModes(new osg::CullFace(osg::CullFace::BACK));
  root->addChild(remotes);
}

// A camera rendering into an FBO read back into an image.
void ChannelRenderer::Impl::add_camera(const std::string& name, int w, int h, const Eigen::Matrix4d& projection) {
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

void ChannelRenderer::Impl::finish_setup() {
  viewer->setSceneData(root.get());
  viewer->realize();
  if (window->makeCurrent()) {
    const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const std::string name = r ? r : "";
    software_gl = name.find("llvmpipe") != std::string::npos || name.find("softpipe") != std::string::npos;
    window->releaseContext();
  }
}

void ChannelRenderer::Impl::attach_ruts() {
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

void ChannelRenderer::Impl::update_terrain_lod(const std::vector<Eigen::Matrix4d>& views, const Eigen::Vector3d& eye) {
  if (!roam || pattern) return;
  terrain::RoamView view;
  view.eye = {eye.x(), eye.y(), eye.z()};
  for (std::size_t i = 0; i < views.size(); ++i) view.frusta.push_back(frustum_planes(projections[i] * views[i]));
  roam->update(view);
  terrain_tris = roam->triangles();
}

void ChannelRenderer::Impl::update_ruts(const Eigen::Vector3d& eye, const Eigen::Isometry3d& world_from_body) {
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

void ChannelRenderer::Impl::draw(const std::vector<Eigen::Matrix4d>& views, const Eigen::Vector3d& eye,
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
  remotes->setNodeMask(pattern ? 0u : ~0u);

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

}  // namespace cabsim::render
