#!/bin/bash
# A session on a full file system (a real 200 KB tmpfs): the recording, the log or the summary
# that cannot be written is named at once with the reason, the session stops cleanly (or goes on,
# --on-write-error continue), and cabsim exits 3; what was written of the recording replays.
# Skipped (exit 77) where mounting a tmpfs is not permitted (not root, in a container without it).
set -u
cabsim="$1"
dir=$(mktemp -d)
small="$dir/small"
mkdir -p "$small"
if ! mount -t tmpfs -o size=200k tmpfs "$small" 2>/dev/null; then
  rm -rf "$dir"
  echo "SKIP: cannot mount a tmpfs here (needs root or CAP_SYS_ADMIN)"
  exit 77
fi
trap 'umount "$small"; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# 1. The recording on the small file system, the rest beside it: stops at once, exit 3.
"$cabsim" run --fast --duration 120 --record "$small/s.cbrec" --log "$dir/s.csv" --summary "$dir/s.json" \
  >"$dir/out" 2>"$dir/err"
rc=$?
[ $rc -eq 3 ] || fail "recording on a full disk: exit $rc, not 3: $(cat "$dir/err")"
grep -q "^cabsim: error: $small/s.cbrec: cannot write the recording: No space left on device; the session stops" "$dir/err" ||
  fail "no message naming the recording at once: $(cat "$dir/err")"
grep -q '"stopped": "output lost"' "$dir/s.json" || fail "the summary does not say the session stopped for lost output"
grep -q "No space left on device" "$dir/s.json" || fail "the summary does not name the lost output"
sim=$(sed -n 's/.*"sim_time_s": \([0-9.e+-]*\).*/\1/p' "$dir/s.json")
awk -v t="$sim" 'BEGIN { exit !(t > 1 && t < 120) }' || fail "stopped at t = $sim s (expected soon after the disk filled)"
"$cabsim" replay "$small/s.cbrec" --log "$dir/r.csv" >/dev/null 2>"$dir/rerr" || fail "the partial recording does not replay: $(cat "$dir/rerr")"
rows=$(($(wc -l <"$dir/r.csv") - 1))
[ "$rows" -gt 100 ] || fail "only $rows steps of the partial recording replayed"
cmp -s "$dir/r.csv" <(head -n $((rows + 1)) "$dir/s.csv") || fail "the replayed prefix differs from the session's log"
echo "recording: stopped at t = $sim s, $rows steps replay"
rm -f "$small"/*

# 2. The same with --on-write-error continue: reported at once, the session runs its length, exit 3.
"$cabsim" run --fast --duration 120 --record "$small/s.cbrec" --log "$dir/s.csv" --summary "$dir/s.json" \
  --on-write-error continue >"$dir/out" 2>"$dir/err"
rc=$?
[ $rc -eq 3 ] || fail "continue: exit $rc, not 3"
grep -q "s.cbrec: cannot write the recording: No space left on device; the session goes on without it" "$dir/err" ||
  fail "continue: no message at once: $(cat "$dir/err")"
grep -q '"sim_time_s": 120' "$dir/s.json" || fail "continue: the session did not run its 120 s"
[ "$(grep -c 'cannot write the recording' "$dir/err")" -eq 2 ] || fail "continue: reported more than at once and at exit: $(cat "$dir/err")"
rm -f "$small"/*

# 3. The log on the small file system.
"$cabsim" run --fast --duration 120 --log "$small/s.csv" --record "$dir/s2.cbrec" --summary "$dir/s.json" >/dev/null 2>"$dir/err"
rc=$?
[ $rc -eq 3 ] || fail "log on a full disk: exit $rc, not 3"
grep -q "s.csv: cannot write the log: No space left on device" "$dir/err" || fail "no message naming the log: $(cat "$dir/err")"
"$cabsim" replay "$dir/s2.cbrec" --log "$dir/r2.csv" >/dev/null 2>&1 || fail "the recording of a session whose log was lost does not replay"
rm -f "$small"/*

# 4. The summary on a full file system: filled first, so that not even the summary fits.
head -c 300k /dev/zero >"$small/filler" 2>/dev/null
"$cabsim" run --fast --duration 2 --log "$dir/s3.csv" --record "$dir/s3.cbrec" --summary "$small/s.json" >/dev/null 2>"$dir/err"
rc=$?
[ $rc -eq 3 ] || fail "summary on a full disk: exit $rc, not 3: $(cat "$dir/err")"
grep -q "^cabsim: error: $small/s.json: cannot write: No space left on device" "$dir/err" ||
  fail "no message naming the summary: $(cat "$dir/err")"
[ "$(wc -l <"$dir/err")" -eq 1 ] || fail "more than one line for the summary: $(cat "$dir/err")"

# 5. A healthy session still exits 0.
"$cabsim" run --fast --duration 1 --log "$dir/ok.csv" --record "$dir/ok.cbrec" --summary "$dir/ok.json" >/dev/null 2>&1 ||
  fail "a normal session does not exit 0"
echo "full disk: named at once, exit 3, partial recording replays; passed"
