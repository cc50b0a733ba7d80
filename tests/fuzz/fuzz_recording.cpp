// Session recordings (.cbrec): chunks, CRCs, the JSON of the header and events, input records.
#include "fuzz_support.hpp"
#include "sim/session/recording.hpp"

using namespace cabsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto file = fuzz::as_file(fuzz::text_of(data, size), ".cbrec");
  fuzz::refusal_allowed([&] { (void)session::read_recording(file); });
  return 0;
}
