// ns per Magic Formula force evaluation on the real tyre files (Google Benchmark).
//   build-tyre/tests/vehicle/bench_tyre
#include <benchmark/benchmark.h>

#include <string>

#include "sim/vehicle/magic_formula.hpp"

using namespace cabsim::vehicle;

namespace {

const std::string kTyres = std::string(CABSIM_SAMPLE_DATA) + "/tyres/";

// A sweep of combined-slip operating points, so branch prediction and the argument values vary
// as they do in a running vehicle.
void run(benchmark::State& state, const char* file, double fz, double gamma) {
  const MagicFormulaTyre tyre = MagicFormulaTyre::from_file(kTyres + file);
  TyreInput in;
  in.fz_n = fz;
  in.vx_mps = 15.0;
  in.camber_rad = gamma;
  int i = 0;
  for (auto _ : state) {
    in.slip_ratio = -0.3 + 0.6 * static_cast<double>(i % 61) / 60.0;
    in.slip_angle_rad = -0.2 + 0.4 * static_cast<double>(i % 37) / 36.0;
    const TyreOutput out = tyre.forces(in);
    benchmark::DoNotOptimize(out);
    ++i;
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Mf61(benchmark::State& s) { run(s, "MagicFormula61_Parameters.tir", 6752.0, 0.0); }
void BM_Mf61Camber(benchmark::State& s) { run(s, "MagicFormula61_Parameters.tir", 6752.0, 0.03); }
void BM_Mf52(benchmark::State& s) { run(s, "MagicFormula52_Parameters.tir", 9416.6, 0.0); }
void BM_Pac2002Hmmwv(benchmark::State& s) { run(s, "HMMWV_Pac02Tire.tir", 6000.0, 0.0); }
void BM_Mf05TruckEllipse(benchmark::State& s) { run(s, "335_65R22_5_G275MSA_40psi.tir", 16929.0, 0.0); }

}  // namespace

BENCHMARK(BM_Mf61);
BENCHMARK(BM_Mf61Camber);
BENCHMARK(BM_Mf52);
BENCHMARK(BM_Pac2002Hmmwv);
BENCHMARK(BM_Mf05TruckEllipse);
BENCHMARK_MAIN();
