#!/bin/bash
# --log-signals on run and replay: a pattern over standard columns adds nothing (no column twice),
# one that matches nothing yet is a note, not an error, a replay logs the recorded columns (with or
# without the option) byte-identically, and a bad pattern is one error line naming the option.
set -u
cabsim="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
source "$(dirname "$0")/../common/expect_error.sh"  # fail, expect_error

"$cabsim" run --fast --duration 1 --log "$dir/plain.csv" --record "$dir/plain.cbrec" --summary "$dir/plain.json" \
  >/dev/null 2>"$dir/err" || fail "plain run: $(cat "$dir/err")"
"$cabsim" run --fast --duration 1 --log-signals 'vehicle/*' --log "$dir/v.csv" --record "$dir/v.cbrec" \
  --summary "$dir/v.json" >/dev/null 2>"$dir/err" || fail "run --log-signals 'vehicle/*': $(cat "$dir/err")"
[ ! -s "$dir/err" ] || fail "'vehicle/*' matches, yet: $(cat "$dir/err")"
head -1 "$dir/v.csv" | tr ',' '\n' | grep -q '^vehicle/speed$' || fail "vehicle/speed is not logged"
dups=$(head -1 "$dir/v.csv" | tr ',' '\n' | sort | uniq -d)
[ -z "$dups" ] || fail "columns logged twice: $dups"
cmp -s "$dir/plain.csv" "$dir/v.csv" || fail "'vehicle/*' (standard columns all) changed the log"

# A pattern that matches nothing at the start: one note naming it, the run goes on.
"$cabsim" run --fast --duration 1 --log-signals 'traffic/*,vehicle/speed' --log "$dir/t.csv" --record "$dir/t.cbrec" \
  --summary "$dir/t.json" >/dev/null 2>"$dir/err" || fail "run with an unmatched pattern: $(cat "$dir/err")"
[ "$(cat "$dir/err")" = "cabsim: note: --log-signals 'traffic/*' matches no signal at the start; nothing logged for it" ] ||
  fail "the unmatched pattern's note: '$(cat "$dir/err")'"
cmp -s "$dir/plain.csv" "$dir/t.csv" || fail "an unmatched pattern changed the log"

# Replays: the recorded columns, with or without --log-signals.
"$cabsim" replay "$dir/v.cbrec" --log "$dir/r1.csv" >/dev/null 2>"$dir/err" || fail "replay: $(cat "$dir/err")"
cmp -s "$dir/v.csv" "$dir/r1.csv" || fail "the replay's log differs"
"$cabsim" replay "$dir/v.cbrec" --log-signals 'vehicle/*,engine/*' --log "$dir/r2.csv" >/dev/null 2>"$dir/err" ||
  fail "replay --log-signals: $(cat "$dir/err")"
cmp -s "$dir/v.csv" "$dir/r2.csv" || fail "the replay with --log-signals over recorded columns differs"

expect_error "cabsim: error: --log-signals: pattern 1 is empty" run --fast --duration 1 --log-signals ''
expect_error "cabsim: error: --log-signals: pattern 2 is empty" run --fast --duration 1 --log-signals 'vehicle/*,,engine/*'
expect_error "cabsim: error: --log-signals: pattern 1 'peer/\\\\x1b\[2J' has a control byte" \
  run --fast --duration 1 --log-signals "$(printf 'peer/\033[2J')"
expect_error "cabsim: error: --log-signals: pattern 1 is empty" replay "$dir/v.cbrec" --log-signals ''
echo "log signals: passed"
