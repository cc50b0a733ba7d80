#!/bin/bash
# A vehicle whose physics diverges stops `cabsim run` (issue 22). The tyre file is the shipped
# HMMWV one with FNOMIN = 400 N (in the loader's range, absurd for a 35 kN tyre): the load
# sensitivity blows the forces up and the body runs away about 2.8 s in. The run must exit 1
# (CONTRACT: a runtime failure) with one line `cabsim: error: vehicle physics diverged ...`,
# its summary must say why it stopped, its log keep every step's row up to the stop (no NaN),
# and, with the motion room, the platform link must carry the e-stop ramp to park frame by frame
# and never leave the envelope (checked by `cabsim platform-sim`). The recording replays to the
# same stop, the same line and a byte-identical log.
# Usage: divergence.sh build/cabsim SOURCE_DIR
set -u
cabsim="$1"
src="$2"
dir=$(mktemp -d)
ps=
trap '[ -n "$ps" ] && kill $ps 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

sed 's/^FNOMIN .*/FNOMIN = 400 $ absurd: a tenth of a passenger car tyre/' "$src/content/tyres/HMMWV_Pac02Tire.tir" >"$dir/bad.tir"
grep -q '^FNOMIN = 400 ' "$dir/bad.tir" || fail "the tyre file has no FNOMIN line to change"
sed "s|^tir_file = .*|tir_file = \"$dir/bad.tir\"|" "$src/content/vehicles/light_utility_4x4.toml" >"$dir/vehicle.toml"
sed -e "s|^terrain = .*|terrain = \"$src/content/terrains/training_ground.toml\"|" \
    -e "s|^surfaces = .*|surfaces = \"$src/content/surfaces.toml\"|" \
    -e "s|^vehicle = .*|vehicle = \"$dir/vehicle.toml\"|" "$src/content/scenarios/default.toml" >"$dir/scenario.toml"

# A build that leaves rooms out has not their options: the display's, the sound's, the motion's.
run_help=$("$cabsim" run --help)
quiet=(--headless)
grep -q -- '--display ' <<<"$run_help" && quiet+=(--display none)
grep -q -- '--no-sound' <<<"$run_help" && quiet+=(--no-sound)
replay_quiet=()
"$cabsim" replay --help | grep -q -- '--display ' && replay_quiet=(--display none)
motion=()
if grep -q -- '--motion' <<<"$run_help"; then
  port=$((20000 + RANDOM % 20000))
  "$cabsim" platform-sim --listen "udp:127.0.0.1:$port" --duration 8 --report "$dir/platform.json" >/dev/null 2>"$dir/ps.err" &
  ps=$!
  sleep 0.3
  motion=(--motion "udp:127.0.0.1:$port")
fi
# Real time, so the link's frames are the session's steps (the platform check is against them).
"$cabsim" run --scenario "$dir/scenario.toml" --duration 20 "${quiet[@]}" \
  --realtime-priority 0 "${motion[@]}" --log "$dir/run.csv" --summary "$dir/run.json" --record "$dir/run.cbrec" \
  >"$dir/run.out" 2>"$dir/run.err"
rc=$?
[ "$rc" -eq 1 ] || fail "run exited $rc, not 1 (a runtime failure): $(cat "$dir/run.err")"
[ "$(wc -l <"$dir/run.err")" -eq 1 ] || fail "stderr is not one line: $(cat "$dir/run.err")"
grep -Eq '^cabsim: error: vehicle physics diverged at t = [0-9.]+ s .*platform and cab in their safe state$' "$dir/run.err" ||
  fail "not the divergence error: $(cat "$dir/run.err")"

python3 - "$dir/run.json" "$dir/run.csv" <<'PY' || exit 1
import csv, json, math, sys
s = json.load(open(sys.argv[1]))
rows = list(csv.reader(open(sys.argv[2])))
head, body = rows[0], rows[1:]
assert s["physics_ok"] is False, "summary: physics_ok must be false"
assert "diverged" in s.get("stopped", ""), "summary: 'stopped' must say why: %r" % s.get("stopped")
assert s["failure"] == s["stopped"], "summary: 'failure' and 'stopped' differ"
assert 0 < s["steps"] < 2000, "the session should stop early, not run its 20 s: %d steps" % s["steps"]
assert len(body) == s["steps"], "log has %d rows for %d steps" % (len(body), s["steps"])
t = [float(r[0]) for r in body]
assert all(abs(t[i] - 0.01 * (i + 1)) < 1e-9 for i in range(len(t))), "a row is missing or out of order"
assert abs(t[-1] - s["sim_time_s"]) < 1e-9, "the last row is not the stopping step's"
for r in body:
    for name, v in zip(head, r):
        assert math.isfinite(float(v)), "non-finite %s = %s in the log at t = %s" % (name, v, r[0])
print("diverged: stopped after %d steps (%s), %d log rows, all finite" % (s["steps"], s["stopped"], len(body)))
PY

if [ -n "$ps" ]; then
  wait $ps || fail "platform-sim: $(cat "$dir/ps.err")"
  ps=
  python3 - "$dir/platform.json" "$src/calibration/platform.toml" "$dir/run.json" <<'PY' || exit 1
import json, sys, tomllib
r = json.load(open(sys.argv[1]))
cal = tomllib.load(open(sys.argv[2], "rb"))
steps = json.load(open(sys.argv[3]))["steps"]
park = cal["safety"].get("park_length", cal["platform"]["min_length"] + cal["safety"]["end_margin"])
assert r["valid"] == r["received"] > 0, "frames: %d valid of %d" % (r["valid"], r["received"])
for k in ("length_violations", "speed_violations", "jumps", "out_of_order"):
    assert r[k] == 0, "platform-sim counted %d %s" % (r[k], k)
assert r["last_state"] == 4, "the last frame's state is %d, not 4 (e-stop)" % r["last_state"]
assert all(abs(l - park) < 1e-4 for l in r["last_lengths"]), "not at park (%g m): %s" % (park, r["last_lengths"])
print("platform: %d frames for %d steps, all in the envelope, e-stopped to park" % (r["valid"], steps))
PY
fi

"$cabsim" replay "$dir/run.cbrec" --log "$dir/replay.csv" "${replay_quiet[@]}" >/dev/null 2>"$dir/replay.err"
rc=$?
[ "$rc" -eq 1 ] || fail "replay exited $rc, not 1: $(cat "$dir/replay.err")"
cmp -s "$dir/run.err" "$dir/replay.err" || fail "the replay's error differs: $(cat "$dir/replay.err")"
cmp -s "$dir/run.csv" "$dir/replay.csv" || fail "the replay's log differs from the run's"
echo "divergence stops run and replay alike: passed"
