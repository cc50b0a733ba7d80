#pragma once
// Imported driving surfaces (VRML terrain, Adams road files, OpenCRG roads, `cabsim road`
// output): a static triangle mesh in world coordinates (x east, y north, z up, metres) with a
// surface and a friction factor per triangle, and a uniform grid over x-y that answers height,
// normal and ray queries. A uniform grid rather than a BVH or btBvhTriangleMeshShape because
// these meshes are height-field-like (one or a few layers over x-y) and the wheel rays are short
// and nearly vertical: one or two cells per query, no tree walk, no Bullet in the query path.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace cabsim::terrain {

struct SurfaceMesh {
  std::vector<std::array<double, 3>> vertices;         // world metres
  std::vector<std::array<std::uint32_t, 3>> triangles; // indices into vertices
  std::vector<std::uint16_t> triangle_surface;         // index into surface_names, per triangle
  std::vector<float> triangle_friction;                // friction factor (Adams MU), per triangle
  std::vector<std::string> surface_names;              // names in the surface table
  std::string source;                                  // file it came from, for messages

  // Appends a triangle; the surface name is added to surface_names when new.
  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c, const std::string& surface, float friction);
};

struct SurfaceHit {
  double z = 0.0;
  double normal[3] = {0.0, 0.0, 1.0};  // upward (n_z >= 0) for height queries
  std::uint32_t triangle = 0;
};

struct SurfaceRayHit {
  double fraction = 0.0;  // 0 at `from`, 1 at `to`
  double point[3] = {0.0, 0.0, 0.0};
  double normal[3] = {0.0, 0.0, 1.0};  // facing against the ray
  std::uint32_t triangle = 0;
};

class StaticSurface {
public:
  // Validates the mesh (indices in range, finite vertices, one surface and friction per
  // triangle) and builds the grid. Triangles with no area are dropped from the index.
  explicit StaticSurface(SurfaceMesh mesh);

  const SurfaceMesh& mesh() const { return mesh_; }
  const std::array<double, 3>& min_corner() const { return min_; }
  const std::array<double, 3>& max_corner() const { return max_; }

  // The highest triangle over (x, y) among those not vertical in x-y; false if none.
  bool height_at(double x, double y, SurfaceHit& hit) const;
  // First triangle the segment from -> to crosses (either side); false if none.
  bool raycast(const double from[3], const double to[3], SurfaceRayHit& hit) const;

  double cell_m() const { return cell_m_; }
  int grid_columns() const { return columns_; }
  int grid_rows() const { return rows_; }

private:
  void build_index();
  template <class Visit>
  void cells_along(double x0, double y0, double x1, double y1, Visit&& visit) const;

  SurfaceMesh mesh_;
  std::array<double, 3> min_{}, max_{};
  double cell_m_ = 1.0;
  int columns_ = 1, rows_ = 1;
  std::vector<std::uint32_t> cell_start_;  // columns*rows+1 offsets into cell_triangles_
  std::vector<std::uint32_t> cell_triangles_;
};

struct StaticSurfaceOptions {
  // VRML 2.0 is y-up by its specification; some exporters (the Mars Pathfinder terrain of
  // ../shared/data/vrml among them) write z-up. "y" or "z".
  std::string vrml_up_axis = "y";
  // Adams 2D road profiles have no lateral extent; they are laid out this wide about the road's
  // x axis (right profile at -width/2, left at +width/2).
  double rdf_2d_width_m = 10.0;
  // Surface name given to the triangles of every format (friction per triangle comes from the
  // file where it has one: RDF MU).
  std::string surface = "asphalt_dry";
};

// Loads any imported surface by extension: .wrl, .wrl.gz, .wrz (VRML 2.0), .rdf (Adams road),
// .crg (OpenCRG). Unknown extensions and malformed files throw InputError (file:line: what).
std::shared_ptr<const StaticSurface> load_static_surface(const std::filesystem::path& path,
                                                         const StaticSurfaceOptions& options = {});
SurfaceMesh load_surface_mesh(const std::filesystem::path& path, const StaticSurfaceOptions& options = {});

}  // namespace cabsim::terrain
