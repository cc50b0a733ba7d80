#pragma once
// What the classroom room adds to a session (`run --classroom NAME`): the cab's entity state,
// session record and scoring events published on Cyclone DDS, the other cabs as peers in the
// session's world (classroom/peers.hpp), the station's commands obeyed. sim/app/rooms.cpp lists it.
#include <memory>

#include "sim/session/session_part.hpp"

namespace cabsim::classroom {

std::unique_ptr<session::SessionPart> make_session_part();

}  // namespace cabsim::classroom
