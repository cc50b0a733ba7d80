#!/bin/bash
# Every shipped scenario and exercise, run as a user runs it (--fast), must log byte for byte what
# the committed golden log says, and its recording must replay to the same log. The golden logs were
# made before the redesign of issue 15 (the "house"); a change that alters them must say why.
#
#   golden_logs.sh CABSIM SOURCE_DIR           compare
#   golden_logs.sh CABSIM SOURCE_DIR --update  write the golden logs anew (say why in the commit)
set -u
cabsim="$(realpath "$1")"
src="$(realpath "$2")"
update="${3:-}"
golden="$src/tests/data/golden"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$src"
failures=0 passed=0

# The golden files keep the log's SHA-256 and, to say where a difference begins, its header and
# every 100th row (once a simulated second at the default step): the whole logs would be ~20 MB each.
sample() { awk 'NR == 1 || (NR - 2) % 100 == 0' "$1"; }

# Names the first differing row and column of two CSV logs.
first_difference() {
  awk -F, 'NR==FNR { a[FNR]=$0; next }
           FNR==1 { split($0, head, ",") }
           a[FNR] != $0 { n=split(a[FNR], x, ","); split($0, y, ",");
             for (i=1; i<=n; i++) if (x[i] != y[i]) { printf "row %d, column %s: golden %s, now %s\n", FNR, head[i], x[i], y[i]; exit }
             printf "row %d differs\n", FNR; exit }
           END { if (length(a) != FNR) printf "golden has %d rows, now %d\n", length(a), FNR }' "$1" "$2"
}

check() {  # NAME, then the run's options
  local name="$1"; shift
  local log="$dir/$name.csv" rec="$dir/$name.cbrec"
  if ! "$cabsim" run --fast --no-sound --display none "$@" --log "$log" --record "$rec" --summary "$dir/$name.json" \
      >"$dir/$name.out" 2>"$dir/$name.err"; then
    echo "FAIL $name: run exited non-zero: $(tail -3 "$dir/$name.err")"; failures=$((failures+1)); return
  fi
  sample "$log" >"$dir/$name.sampled.csv"
  if [ "$update" = --update ]; then
    sha256sum <"$log" | cut -d' ' -f1 >"$golden/$name.sha256"
    gzip -9n <"$dir/$name.sampled.csv" >"$golden/$name.sampled.csv.gz"
    echo "updated $name"; return
  fi
  if [ ! -f "$golden/$name.sha256" ]; then echo "FAIL $name: no golden log $golden/$name.sha256"; failures=$((failures+1)); return; fi
  if [ "$(sha256sum <"$log" | cut -d' ' -f1)" != "$(cat "$golden/$name.sha256")" ]; then
    gunzip -c "$golden/$name.sampled.csv.gz" >"$dir/$name.golden.csv"
    local where
    where=$(first_difference "$dir/$name.golden.csv" "$dir/$name.sampled.csv")
    echo "FAIL $name: log differs from the golden log: ${where:-between the once-a-second rows kept}"
    failures=$((failures+1)); return
  fi
  if ! "$cabsim" replay "$rec" --log "$dir/$name.replay.csv" >/dev/null 2>"$dir/$name.replay.err"; then
    echo "FAIL $name: replay exited non-zero: $(tail -3 "$dir/$name.replay.err")"; failures=$((failures+1)); return
  fi
  if ! cmp -s "$log" "$dir/$name.replay.csv"; then
    echo "FAIL $name: replay's log differs from the session's: $(first_difference "$log" "$dir/$name.replay.csv")"
    failures=$((failures+1)); return
  fi
  echo "ok $name"; passed=$((passed+1))
}

mkdir -p "$golden"
for f in content/scenarios/*.toml; do check "scenario-$(basename "$f" .toml)" --scenario "$f"; done
# A classroom exercise (the convoy) runs only with other cabs: tests/classroom/classroom_cabs.sh
# runs it, replays each cab's recording and compares the logs.
for f in content/exercises/*.toml; do
  if grep -q 'classroom/' "$f"; then echo "classroom exercise, tested with the classroom: $(basename "$f")"; continue; fi
  check "exercise-$(basename "$f" .toml)" --exercise "$f"
done
# The motion room in the loop too (its signals are logged); nobody listens on the port.
check "motion-default" --scenario content/scenarios/default.toml --duration 30 --motion udp:127.0.0.1:9
[ "$update" = --update ] && exit "$failures"
echo "golden: $passed passed, $failures failed"
[ "$failures" = 0 ]
