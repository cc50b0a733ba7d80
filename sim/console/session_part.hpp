#pragma once
#include <memory>

#include "sim/session/session_part.hpp"

namespace cabsim::console {
// The instructor console (--console PORT): one server and token for the whole command, attached
// to each session it serves; a reset or a scenario chosen in the console ends the session and
// asks for the next. Its forms and thumbnails are what the parts before it offered.
std::unique_ptr<session::SessionPart> make_session_part();
}  // namespace cabsim::console
