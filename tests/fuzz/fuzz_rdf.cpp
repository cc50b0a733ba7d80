// Adams road data files (.rdf), 2D and 3D, and the surface index built from what loads.
#include "fuzz_support.hpp"
#include "sim/terrain/import_rdf.hpp"
#include "sim/terrain/static_surface.hpp"

using namespace cabsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::as_file(fuzz::text_of(data, size), ".rdf");
  fuzz::refusal_allowed([&] {
    const terrain::StaticSurface surface(terrain::load_rdf(file));
    terrain::SurfaceHit hit;
    (void)surface.height_at(0.5, 0.5, hit);
  });
  return 0;
}
