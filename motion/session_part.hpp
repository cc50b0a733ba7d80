#pragma once
#include <memory>

#include "sim/session/session_part.hpp"

namespace cabsim::motion {
// The motion platform (--motion: washout, kinematics, envelope, link; its tuning recorded and
// replayed) and LFS OutSim for motion software with its own washout (--outsim, run only).
std::unique_ptr<session::SessionPart> make_session_part();
}  // namespace cabsim::motion
