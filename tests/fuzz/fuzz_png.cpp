// PNG height maps and colour images (libpng behind our error and warning handlers).
#include "fuzz_support.hpp"
#include "sim/terrain/heightmap.hpp"

using namespace cabsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::as_file(fuzz::text_of(data, size), ".png");
  fuzz::refusal_allowed([&] { (void)terrain::load_heightmap_png(file, {}); });
  fuzz::refusal_allowed([&] { (void)terrain::load_rgb_png(file); });
  return 0;
}
