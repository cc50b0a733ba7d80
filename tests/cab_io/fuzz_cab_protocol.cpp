// libFuzzer target for the cab line parsers (issue 7): any bytes, in any pieces, must not crash,
// hang or grow the reassembly buffer, and every line accepted must re-encode to itself.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cab_io/cab_protocol.hpp"

using namespace cabsim::cab;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const char* bytes = reinterpret_cast<const char*>(data);
  // The first byte picks the piece size, so splits across reads are explored too.
  const std::size_t piece = size > 0 ? 1 + data[0] % 64 : 1;
  CabInDecoder decoder;
  std::uint64_t frames = 0;
  for (std::size_t at = 0; at < size; at += piece) {
    const std::size_t n = size - at < piece ? size - at : piece;
    decoder.feed(bytes + at, n, [&](const CabInFrame& f) {
      ++frames;
      CabInFrame again;
      if (parse_cabin(encode_cabin(f), again) != LineError::none || !(again == f)) __builtin_trap();
    });
    if (decoder.buffered() > LineAssembler::kCapacity) __builtin_trap();
  }
  if (decoder.stats().lines_ok != frames) __builtin_trap();

  const std::string_view whole(bytes, size);
  CabInFrame in;
  if (parse_cabin(whole, in) == LineError::none && encode_cabin(in) != whole) {
    // Accepted text may differ from our encoding only in leading zeros or hex case of buttons.
    CabInFrame again;
    if (parse_cabin(encode_cabin(in), again) != LineError::none || !(again == in)) __builtin_trap();
  }
  CabOutFrame out;
  if (parse_cabout(whole, out) == LineError::none) {
    CabOutFrame again;
    if (parse_cabout(encode_cabout(out), again) != LineError::none || !(again == out)) __builtin_trap();
  }
  return 0;
}
