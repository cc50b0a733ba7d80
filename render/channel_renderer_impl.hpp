#pragma once
// The channel renderer's state (render/channel_renderer.hpp's Impl), shared by its two files:
// channel_context.cpp (context, scene, cameras, a frame's drawing) and channel_renderer.cpp (what
// the scene shows). OSG types: for those two files only.
#include <memory>
#include <string>
#include <vector>

#include <osg/Camera>
#include <osg/Geode>
#include <osg/Image>
#include <osg/MatrixTransform>
#include <osg/Program>
#include <osgViewer/Viewer>

#include "render/channel_renderer.hpp"
#include "render/egl_window.hpp"
#include "render/hud.hpp"
#include "render/roam_terrain.hpp"
#include "render/rut_patches.hpp"
#include "render/window_targets.hpp"

namespace cabsim::render {

struct ChannelRenderer::Impl {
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
  // The remote vehicles (set_remote_vehicles()): per kind its body's mesh and its wheels'
  // meshes, built when a vehicle of it is first drawn; per vehicle its own transforms sharing
  // them, under `remotes`.
  struct RemoteKind {
    osg::ref_ptr<osg::Geode> body, grey_body;  // null: the model has no visible body
    WheelSet wheel_meshes;          // not in the scene: what the vehicles' wheels draw
  };
  struct RemoteNode {
    std::size_t kind = 0;
    osg::ref_ptr<osg::Group> root;
    osg::ref_ptr<osg::MatrixTransform> body;
    osg::ref_ptr<osg::Uniform> body_model;
    bool grey = false;  // its body the kind's grey one (stale)
    std::unique_ptr<WheelSet> wheels;
  };
  osg::ref_ptr<osg::Group> remotes;
  std::vector<std::unique_ptr<RemoteKind>> remote_kinds;  // by kind index; null until first drawn
  std::vector<RemoteNode> remote_nodes;                   // by the remote vehicle's index
  std::size_t remotes_drawn = 0;
  RemoteNode make_remote_node(const std::vector<VehicleModel>& models, std::size_t kind);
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

  ~Impl();
};

}  // namespace cabsim::render
