#pragma once
// The tyre model of each axle. Military trucks mix tyres (a wide single front, twin or narrower
// rears), so an axle may name its own tyre ([axle.tyre]); an axle that does not shares the
// vehicle's [tyre]. The physics, the layout (wheel_layout.hpp), the drawing and the sound all
// take a wheel's tyre from here.
#include <cstddef>
#include <memory>
#include <vector>

#include "sim/vehicle/tyre.hpp"
#include "sim/vehicle/vehicle_def.hpp"

namespace cabsim::vehicle {

// The tyre model a definition names: the Magic Formula from its .tir file, or the simple tyre.
std::unique_ptr<TyreModel> make_tyre(const TyreDef& def);

class AxleTyres {
public:
  explicit AxleTyres(const VehicleDef& def);

  const TyreModel& of_axle(std::size_t axle) const { return *by_axle_[axle]; }
  const TyreModel& of_wheel(int wheel) const { return of_axle(static_cast<std::size_t>(wheel / 2)); }
  std::size_t axle_count() const { return by_axle_.size(); }
  // Every axle on the vehicle's own tyre (no [axle.tyre]): one model, one set of numbers.
  bool uniform() const { return uniform_; }

private:
  std::vector<std::shared_ptr<const TyreModel>> by_axle_;
  bool uniform_ = true;
};

}  // namespace cabsim::vehicle
