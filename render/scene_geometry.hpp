#pragma once
// The channel renderer's geometry builders and GL helpers (OSG types: render/ only): matrices,
// shader programs, the sky dome, bodies and scenario objects, the grid terrain, the pattern
// ground. Pure builders: each returns new nodes and keeps no state.
#include <array>
#include <cstddef>
#include <string>

#include <Eigen/Core>
#include <osg/Geode>
#include <osg/Geometry>
#include <osg/Matrixd>
#include <osg/Matrixf>
#include <osg/Program>

#include "render/channel_renderer.hpp"
#include "sim/terrain/heightmap.hpp"

namespace cabsim::render {

// Column-vector Eigen matrices as OSG's (row vectors: the transpose).
osg::Matrixd to_osg(const Eigen::Matrix4d& m);
osg::Matrixf to_osgf(const Eigen::Matrix4d& m);
osg::Vec3 vec3(const std::array<float, 3>& a);

// A program of two shaders of the data root's shaders/ (sim/core/paths.hpp). `defines` (names
// separated by spaces, or empty) are defined in both shaders, on the line after their #version.
osg::ref_ptr<osg::Program> make_program(const std::string& vert, const std::string& frag, const std::string& defines = "");

// A lat-long sphere seen from inside, for sky.vert (its vertices are directions times `radius`).
osg::ref_ptr<osg::Geometry> make_sky_dome(float radius);
// A box of full `size` about its centre, one colour.
osg::ref_ptr<osg::Geometry> make_box(const Eigen::Vector3d& size, const std::array<float, 3>& color);
// A scenario object's shape about its body origin, in the colours such things have on a test ground.
osg::ref_ptr<osg::Geometry> make_object(const SceneObject& o);
// The name of a render bin that draws its drawables nearest first (OSG's bins sort by state).
const char* front_to_back_bin();
// The whole map as a grid of every k-th height (maps ROAM cannot take), in tiles; adds its
// triangle count to `triangles`.
osg::ref_ptr<osg::Geode> grid_geode(const terrain::Heightmap& hm, int max_grid, std::size_t& triangles);
// Pattern mode's ground: a flat square, 2 km a side, at height ground_z.
osg::ref_ptr<osg::Geometry> pattern_ground(double ground_z);

}  // namespace cabsim::render
