// A datagram as the DIS port receives it: decoded (dropped with a reason, or a PDU), a PDU
// re-encoded and decoded to the same fields, and dead-reckoned as a receiver would. Nothing else
// may happen: no crash, no exception, no sanitizer finding, no read past the datagram.
#include <cstdlib>
#include <vector>

#include "dis/dead_reckoning.hpp"
#include "dis/pdu.hpp"
#include "dis/sender.hpp"

using namespace cabsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // A copy of exactly `size` bytes, so AddressSanitizer sees a read past the datagram.
  const std::vector<std::uint8_t> datagram(data, data + size);
  const dis::Decoded d = dis::decode(datagram.data(), datagram.size());
  if (!d.pdu) return 0;
  dis::EntityStatePdu p = *d.pdu;
  p.variable_parameters = 0;  // the encoder sends none
  const std::vector<std::uint8_t> again = dis::encode(p);
  const dis::Decoded d2 = dis::decode(again.data(), again.size());
  if (!d2.pdu || d2.pdu->id != p.id || d2.pdu->location_m != p.location_m || d2.pdu->marking != p.marking) std::abort();
  const dis::KinematicState s = dis::kinematics_of(p);
  for (double t : {0.0, 0.5, 6.0}) (void)dis::dead_reckon(s, t);
  return 0;
}
