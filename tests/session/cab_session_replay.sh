#!/bin/bash
# A session driven over the cab link by the cab emulator: it drives, sends $CABOUT back, goes
# to the safe state when the emulator stops, and its recording replays to a byte-identical log.
set -u
cabsim="$1"
script="$2"
dir=$(mktemp -d)
trap 'kill $sim 2>/dev/null; rm -rf "$dir"' EXIT
port=$((20000 + RANDOM % 20000))
"$cabsim" run --duration 8 --cab-input "udp:127.0.0.1:$port" --log "$dir/s.csv" --record "$dir/s.cbrec" \
  --summary "$dir/s.json" >"$dir/run.out" 2>"$dir/run.err" &
sim=$!
sleep 1
"$cabsim" cab-sim --to "udp:127.0.0.1:$port" --csv "$script" --linger 0.5 >"$dir/cab.out" 2>"$dir/cab.err" || {
  echo "FAIL: cab-sim: $(cat "$dir/cab.err")"; exit 1; }
wait $sim || { echo "FAIL: run exited $?: $(cat "$dir/run.err")"; exit 1; }
grep -q '^\$CABOUT,' "$dir/cab.out" || { echo "FAIL: no \$CABOUT line came back"; exit 1; }
python3 - "$dir/s.csv" <<'PY' || exit 1
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
link = [float(r["cab/link_ok"]) for r in rows]
safe = [float(r["session/safe_state"]) for r in rows]
thr = [float(r["input/throttle"]) for r in rows]
assert max(link) == 1.0, "the cab link never came up"
assert link[-1] == 0.0 and safe[-1] == 1.0, "after the emulator stopped the session must be in its safe state"
assert max(thr) > 0.1, "the cab's throttle never reached the vehicle"
assert thr[-1] == 0.0, "safe state: throttle 0"
print("cab session: link up in %d of %d steps, safe state at the end" % (int(sum(link)), len(rows)))
PY
"$cabsim" replay "$dir/s.cbrec" --log "$dir/r.csv" >/dev/null 2>"$dir/replay.err" || { echo "FAIL: replay: $(cat "$dir/replay.err")"; exit 1; }
cmp "$dir/s.csv" "$dir/r.csv" || { echo "FAIL: the replay's log differs from the cab session's"; exit 1; }
echo "cab session replays byte-identically: passed"
