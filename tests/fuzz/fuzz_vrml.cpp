// VRML 2.0 scenes, plain and gzip: the first byte's low bit gzips the rest first, so the parser
// behind the inflater is reached as well as the inflater itself (a mutated .wrl.gz seed).
#include <zlib.h>

#include <vector>

#include "fuzz_support.hpp"
#include "sim/terrain/import_vrml.hpp"
#include "sim/terrain/static_surface.hpp"

using namespace cabsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  std::string_view text = fuzz::text_of(data + 1, size - 1);
  std::vector<Bytef> packed;
  if (data[0] & 1) {
    uLongf n = compressBound(static_cast<uLong>(text.size())) + 32;
    packed.resize(n);
    z_stream z{};
    deflateInit2(&z, 1, Z_DEFLATED, 15 + 16, 8, Z_DEFAULT_STRATEGY);  // a gzip stream
    z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(text.data()));
    z.avail_in = static_cast<uInt>(text.size());
    z.next_out = packed.data();
    z.avail_out = static_cast<uInt>(packed.size());
    deflate(&z, Z_FINISH);
    packed.resize(z.total_out);
    deflateEnd(&z);
    text = std::string_view(reinterpret_cast<const char*>(packed.data()), packed.size());
  }
  const auto file = fuzz::as_file(text, (data[0] & 1) ? ".wrl.gz" : ".wrl");
  fuzz::refusal_allowed([&] {
    const terrain::StaticSurface surface(terrain::load_vrml(file));
    terrain::SurfaceHit hit;
    (void)surface.height_at(0.0, 0.0, hit);
  });
  return 0;
}
