// The motion link: datagrams, SLIP framing over a serial line, and the Moog base's feedback.
#include <span>

#include "fuzz_support.hpp"
#include "motion/link_protocol.hpp"
#include "motion/moog.hpp"

using namespace cabsim::motion;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  DecodeError error;
  if (const auto record = decode(bytes, error)) {
    const Datagram again = encode(*record);  // what decodes encodes to the same bytes
    if (size != again.size() || !std::equal(again.begin(), again.end(), data)) __builtin_trap();
  }
  if (const auto feedback = moog_decode_response(bytes)) {
    (void)moog_fault_names(feedback->faults);
    (void)moog_machine_state_name(feedback->machine_state());
  }
  SlipDecoder slip;
  slip.feed(bytes, [&](std::span<const std::uint8_t> frame) {
    if (frame.size() > 1024) __builtin_trap();  // the decoder's frame limit
    DecodeError e;
    (void)decode(frame, e);
  });
  return 0;
}
