#pragma once
// The session tests' options: a quiet session stepped as fast as it computes.
#include <filesystem>

#include "sim/session/session.hpp"

namespace cabsim::test {

inline session::SessionOptions fast_options(double duration_s, const std::filesystem::path& log,
                                            const std::filesystem::path& record = {}) {
  session::SessionOptions o;
  o.duration_s = duration_s;
  o.fast = true;
  o.quiet = true;
  o.log_csv = log;
  o.record_file = record;
  return o;
}

}  // namespace cabsim::test
