// Parser throughput (issue 7: at least 1 million $CABIN lines per second). Google Benchmark;
// prints lines per second as items_per_second.
#include <benchmark/benchmark.h>

#include <random>
#include <string>

#include "cab_io/cab_protocol.hpp"

using namespace cabsim::cab;

namespace {

std::string stream_of(int lines) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> steer(-10000, 10000), pedal(0, 10000), gear(-1, 9), buttons(0, 0x3FF);
  std::string s;
  for (int i = 0; i < lines; ++i)
    s += encode_cabin({static_cast<std::uint16_t>(i), steer(rng), pedal(rng), pedal(rng), pedal(rng), gear(rng),
                       static_cast<std::uint16_t>(buttons(rng))}) + "\r\n";
  return s;
}

// As it comes off a serial port or a socket: in reads of `chunk` bytes.
void BM_DecodeCabin(benchmark::State& state) {
  const int lines = 10000;
  const std::string bytes = stream_of(lines);
  const auto chunk = static_cast<std::size_t>(state.range(0));
  std::int64_t sum = 0;
  for (auto _ : state) {
    CabInDecoder d;
    for (std::size_t at = 0; at < bytes.size(); at += chunk)
      d.feed(bytes.data() + at, std::min(chunk, bytes.size() - at), [&](const CabInFrame& f) { sum += f.steer; });
    benchmark::DoNotOptimize(sum);
    if (d.stats().lines_ok != static_cast<std::uint64_t>(lines)) state.SkipWithError("lines lost");
  }
  state.SetItemsProcessed(state.iterations() * lines);
  state.SetBytesProcessed(state.iterations() * static_cast<std::int64_t>(bytes.size()));
}
BENCHMARK(BM_DecodeCabin)->Arg(64)->Arg(2048);

void BM_EncodeCabout(benchmark::State& state) {
  CabOutFrame f{0, 1234, 2500, 3, 0x15, -3500};
  for (auto _ : state) {
    ++f.seq;
    benchmark::DoNotOptimize(encode_cabout(f));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_EncodeCabout);

}  // namespace

BENCHMARK_MAIN();
