#pragma once
#include <memory>

#include "sim/session/session_part.hpp"

namespace cabsim::session {
// The training exercise (--exercise FILE): its scenario, events and scoring in a run; a replay
// re-scores the exercise its recording holds.
std::unique_ptr<SessionPart> make_exercise_part();
}  // namespace cabsim::session
