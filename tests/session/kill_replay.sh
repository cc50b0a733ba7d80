#!/bin/bash
# A real-time session killed with SIGKILL loses at most its last second and still replays.
set -u
cabsim="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$cabsim" run --duration 30 --record "$dir/s.cbrec" --log "$dir/s.csv" --summary "$dir/s.json" >/dev/null 2>&1 &
pid=$!
sleep 3.5
kill -9 $pid
wait $pid 2>/dev/null
"$cabsim" replay "$dir/s.cbrec" --log "$dir/r.csv" >"$dir/out" 2>"$dir/err"
rc=$?
[ $rc -eq 0 ] || { echo "FAIL: replay exited $rc: $(cat "$dir/err")"; exit 1; }
grep -q "incomplete" "$dir/err" || { echo "FAIL: replay did not say the recording was incomplete"; exit 1; }
rows=$(($(wc -l <"$dir/r.csv") - 1))
# 3.5 s of wall time at 100 steps/s is ~350 steps (less the start-up); at most 1 s (100 steps) lost.
[ $rows -ge 200 ] || { echo "FAIL: only $rows steps replayed"; exit 1; }
cmp -n "$(stat -c %s "$dir/r.csv")" "$dir/r.csv" "$dir/s.csv" 2>/dev/null || {
  # The killed session's own log may be shorter than the replay (stdio buffering); compare the
  # common prefix the other way round then.
  cmp -n "$(stat -c %s "$dir/s.csv")" "$dir/r.csv" "$dir/s.csv" || { echo "FAIL: replay differs from the session"; exit 1; }
}
echo "killed session replays: $rows steps, passed"
