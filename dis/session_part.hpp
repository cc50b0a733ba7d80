#pragma once
// What the DIS room adds to a session (`run --dis udp:ADDR:PORT`): the cab's Entity State PDUs
// out to ADDR:PORT when the receivers' dead reckoning drifts past the thresholds (and at every
// heartbeat), and the entity state PDUs other simulators send to PORT in, recorded as the step's
// arrivals and applied to the entity table (dis/entities.hpp), so a replay re-runs them without
// the network. sim/app/rooms.cpp lists it.
#include <memory>

#include "sim/session/session_part.hpp"

namespace cabsim::dis {

std::unique_ptr<session::SessionPart> make_session_part();

}  // namespace cabsim::dis
