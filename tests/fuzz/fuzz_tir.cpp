// .tir tyre property files: the reader, the Magic Formula's checks, and forces from what loads.
#include "fuzz_support.hpp"
#include "sim/vehicle/magic_formula.hpp"
#include "sim/vehicle/tir_file.hpp"

using namespace cabsim;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::refusal_allowed([&] {
    const vehicle::MagicFormulaTyre tyre(vehicle::TirFile::parse(fuzz::text_of(data, size), "fuzz.tir"));
    for (double kappa : {-1.0, -0.05, 0.0, 0.1}) {
      vehicle::TyreInput in;
      in.fz_n = 4000.0;
      in.slip_ratio = kappa;
      in.slip_angle_rad = 0.05;
      in.vx_mps = 10.0;
      (void)tyre.forces(in);
    }
  });
  return 0;
}
