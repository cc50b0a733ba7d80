#!/bin/bash
# Bad input gives exit 2 and exactly one line on stderr: cabsim: error: FILE:LINE:COL: what
set -u
cabsim="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
source "$(dirname "$0")/../common/expect_error.sh"  # fail, expect_error

expect_error "cabsim: error: /no/such.toml: cannot open" run --fast --duration 1 --scenario /no/such.toml
printf 'title = "x"\nterrain = "t"\nvehicle = "v"\n[start]\nx_m = 0\ny_m = 0\nspeed_mps = 99\n' >"$dir/s.toml"
expect_error "s.toml:7:13: 'start.speed_mps': value 99 is out of range; allowed range \[0, 60\]" run --fast --scenario "$dir/s.toml"
printf 't,steer\n' >"$dir/in.csv"
expect_error "in.csv:1:1: header must be" run --fast --duration 1 --inputs "$dir/in.csv"
expect_error "cabsim: error:" run --fast --duration -3
expect_error "cabsim: error:" frobnicate
expect_error "not a cabsim recording" replay "$dir/in.csv"
if [ "${CABSIM_WITH_RENDER:-0}" = 1 ]; then
  expect_error "display-size: Value 10 not in range 16 to 4096" run --fast --duration 1 --display-size 10x270
  expect_error "display-view: bogus not in" run --fast --duration 1 --display-view bogus
fi
expect_error "on-write-error: sometimes not in {stop,continue}" run --fast --duration 1 --on-write-error sometimes
expect_error "realtime-priority" run --duration 1 --realtime-priority 150
# Output lost at run time (a full disk: /dev/full fails every write) is exit 3 (output lost, see
# full_disk.sh) with one line that names the file and the cause, never exit 0 beside an empty summary.
"$cabsim" run --fast --duration 0.5 --log "$dir/l.csv" --record "$dir/l.cbrec" --summary /dev/full >"$dir/out" 2>"$dir/err"
rc=$?
[ $rc -eq 3 ] || fail "a summary on a full disk exited $rc, expected 3 ($(cat "$dir/err"))"
[ "$(cat "$dir/err")" = "cabsim: error: /dev/full: cannot write: No space left on device" ] ||
  fail "a summary on a full disk: '$(cat "$dir/err")'"
"$cabsim" list scenarios >/dev/full 2>"$dir/err"
rc=$?
[ $rc -eq 1 ] || fail "list to a full disk exited $rc, expected 1"
[ "$(cat "$dir/err")" = "cabsim: error: standard output: cannot write" ] || fail "list to a full disk: '$(cat "$dir/err")'"
echo "cli errors: all passed"
