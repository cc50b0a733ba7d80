#pragma once
// An integer read from JSON that came from outside (a recording, a network sample): nlohmann's
// get<integer>() of a floating-point value out of the integer's range is undefined behaviour
// (found by fuzzing the classroom's recorded samples), so a value that is not an integer, or does
// not fit, is refused with nlohmann's own type_error, which the callers already catch.
#include <cstdint>
#include <limits>
#include <type_traits>

#include <nlohmann/json.hpp>

namespace cabsim {

template <class T>
T json_integer(const nlohmann::json& j) {
  static_assert(std::is_integral_v<T>);
  const bool fits = j.is_number_unsigned()  ? j.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                    : j.is_number_integer() ? (std::is_signed_v<T> ? j.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                                                         j.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max())
                                                                   : j.get<std::int64_t>() >= 0 &&
                                                                         static_cast<std::uint64_t>(j.get<std::int64_t>()) <=
                                                                             static_cast<std::uint64_t>(std::numeric_limits<T>::max()))
                                            : false;
  if (!fits) throw nlohmann::json::type_error::create(302, "expected an integer in range, not " + j.dump(), &j);
  return j.is_number_unsigned() ? static_cast<T>(j.get<std::uint64_t>()) : static_cast<T>(j.get<std::int64_t>());
}

}  // namespace cabsim
