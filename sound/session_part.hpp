#pragma once
#include <memory>

#include "sim/session/session_part.hpp"

namespace cabsim::sound {
// The session's sound: --audio-out renders it to a WAV file (run and replay); a session paced in
// real time plays it on the sound device unless --no-sound.
std::unique_ptr<session::SessionPart> make_session_part();
}  // namespace cabsim::sound
