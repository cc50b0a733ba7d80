#pragma once
#include <memory>

#include "sim/session/session_part.hpp"

namespace cabsim::cab {
// The driver's seat of a run: the cab link (--cab-input: the cab's lines in, $CABOUT and the
// instruments out) or, at a desk, a game controller and the keyboard (--controller), each the
// session's input source. A replay takes the recorded inputs instead: it adds nothing.
std::unique_ptr<session::SessionPart> make_session_part();
}  // namespace cabsim::cab
