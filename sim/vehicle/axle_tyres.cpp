#include "sim/vehicle/axle_tyres.hpp"

#include "sim/vehicle/magic_formula.hpp"
#include "sim/vehicle/simple_tyre.hpp"

namespace cabsim::vehicle {

std::unique_ptr<TyreModel> make_tyre(const TyreDef& def) {
  if (!def.tir_file.empty()) return std::make_unique<MagicFormulaTyre>(MagicFormulaTyre::from_file(def.tir_file));
  return std::make_unique<SimpleTyre>(def.simple);
}

AxleTyres::AxleTyres(const VehicleDef& def) {
  // One model for all axles on the vehicle's tyre (its .tir file read once); one of its own for
  // each axle that names a tyre.
  const std::shared_ptr<const TyreModel> vehicle_tyre = make_tyre(def.tyre);
  for (const AxleDef& axle : def.axles) {
    if (axle.tyre) {
      by_axle_.push_back(make_tyre(*axle.tyre));
      uniform_ = false;
    } else {
      by_axle_.push_back(vehicle_tyre);
    }
  }
}

}  // namespace cabsim::vehicle
