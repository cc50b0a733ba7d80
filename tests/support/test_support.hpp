#pragma once
// Small helpers shared by the rooms' tests.
#include <chrono>
#include <functional>
#include <thread>

#include <gtest/gtest.h>

#include "sim/core/error.hpp"

namespace cabsim::test {

// The InputError a callable throws (fails the test when it throws nothing).
template <class F>
InputError error_of(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError thrown";
  return InputError("none");
}

// Polls `condition` every millisecond until it holds or `limit` has passed; returns its last value.
inline bool wait_until(const std::function<bool()>& condition,
                       std::chrono::milliseconds limit = std::chrono::milliseconds(3000)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (condition()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return condition();
}

}  // namespace cabsim::test
