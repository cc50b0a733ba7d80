#!/bin/bash
# `cabsim ig --display window` on an X server of its own (Xvfb, Debian's xvfb): a host cab in real
# time and an IG drawing two screens into one window for 3 s. The IG shows frames (its frame log:
# over 30 in 3 s), each of a simulation time within a sample period (10 ms; 20 if one was lost)
# below the newest sample it had, and the times drawn never go back. Skipped (77) without xvfb-run.
set -u
cabsim="$1"
command -v xvfb-run >/dev/null || { echo "no xvfb-run: skipped"; exit 77; }
dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
. "$(dirname "$0")/../classroom/loopback_dds.sh"
domain=$(own_domain 220 13)
timeout 60 xvfb-run -a -s "-screen 0 1280x720x24" "$cabsim" ig --classroom ig-window --dds-domain $domain --cab host \
  --screen front_left,front_right --display window --duration 3 --frame-log "$dir/frames.csv" >"$dir/ig.out" 2>&1 &
sleep 3
timeout 60 "$cabsim" run --classroom ig-window --dds-domain $domain --cab-id host --duration 6 --display none \
  >"$dir/host.out" 2>&1 || fail "host: $(tail -3 "$dir/host.out")"
wait
grep -q "frames of cab 'host'" "$dir/ig.out" || fail "ig: $(tail -3 "$dir/ig.out")"
python3 - "$dir/frames.csv" <<'PY' || exit 1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) > 30, f"{len(rows)} frames in 3 s"
drawn = [float(r["time_s"]) for r in rows]
assert all(b >= a for a, b in zip(drawn, drawn[1:])), "a frame went back in time"
for r in rows:
    lag = float(r["sample_time_s"]) - float(r["time_s"])
    assert -1e-9 <= lag <= 0.020 + 1e-9, ("drawn more than two sample periods behind its newest sample", r)
print(f"{len(rows)} frames shown in 3 s")
PY
