// OpenCRG roads (text and binary data), their mesh and its index.
#include "fuzz_support.hpp"
#include "sim/terrain/import_crg.hpp"
#include "sim/terrain/static_surface.hpp"

using namespace cabsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::as_file(fuzz::text_of(data, size), ".crg");
  fuzz::refusal_allowed([&] {
    const terrain::CrgRoad road = terrain::load_crg(file);
    const terrain::StaticSurface surface(terrain::crg_mesh(road));
    terrain::SurfaceHit hit;
    (void)surface.height_at(road.u_start_m, 0.0, hit);
  });
  return 0;
}
