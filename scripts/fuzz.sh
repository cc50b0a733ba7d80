#!/bin/bash
# Fuzzes every parser (issue 22): builds the libFuzzer targets with clang, AddressSanitizer and
# UBSan (tests/fuzz, the parser sources only), runs the parsing and core rooms' unit tests built
# the same way, then each target for SECONDS (default 20) over its committed seeds. New inputs go to the build tree; a crash leaves its input in
# build-fuzz/crashes/ and fails the script (fix it and keep it as a regression test).
#   bash scripts/fuzz.sh [SECONDS]
set -euo pipefail
seconds=${1:-20}
cd "$(dirname "$0")/.."
build=${CABSIM_FUZZ_BUILD:-build-fuzz}
launcher=()
if command -v ccache >/dev/null; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
fi
cmake -S . -B "$build" -DCABSIM_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang "${launcher[@]}" >/dev/null
cmake --build "$build" -j"$(nproc)"

# The parsing and core rooms' unit tests, built with the same sanitizers, first.
"$build/tests/fuzz/sanitized_parser_tests" --gtest_brief=1

targets=(tir rdf crg vrml png toml recording motion_link console classroom dis cab_protocol)
mkdir -p "$build/crashes"
failed=()
for t in "${targets[@]}"; do
  seeds=tests/fuzz/corpus/$t
  [ "$t" = cab_protocol ] && seeds=tests/cab_io/fuzz_corpus
  mkdir -p "$build/corpus/$t"
  echo "fuzz: $t for ${seconds} s"
  # -timeout: one input may take 10 s at most (a hang is a finding); -rss_limit_mb bounds memory.
  if ! "$build/tests/fuzz/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -max_len=65536 \
        -print_final_stats=1 -artifact_prefix="$build/crashes/$t-" "$build/corpus/$t" "$seeds" \
        >"$build/fuzz_$t.log" 2>&1; then
    failed+=("$t")
    tail -n 40 "$build/fuzz_$t.log"
  fi
  grep -E "^stat::number_of_executed_units|^stat::new_units_added" "$build/fuzz_$t.log" | tr '\n' ' ' || true
  echo
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: FAILED: ${failed[*]} (inputs in $build/crashes/)"
  exit 1
fi
echo "fuzz: all ${#targets[@]} targets ran ${seconds} s each without a finding"
