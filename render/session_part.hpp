#pragma once
#include <memory>

#include "sim/session/session_part.hpp"

namespace cabsim::render {
// The windows' channels drawn for a session, run or replay: exported as frames (--frames) or a
// video (--video), and shown live (--display) on the render thread.
std::unique_ptr<session::SessionPart> make_session_part();
}  // namespace cabsim::render
