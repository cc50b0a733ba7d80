#!/bin/bash
# An exercise run as the school runs it: scored in the summary, replayed to the same score, and
# turned into the trainee's report.
set -u
cabsim="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
"$cabsim" run --fast --exercise content/exercises/slope_start.toml --log "$dir/s.csv" --record "$dir/s.cbrec" \
  --summary "$dir/s.json" >"$dir/out" 2>"$dir/err" || fail "run: $(cat "$dir/err")"
grep -q "cabsim: exercise: score" "$dir/out" || fail "no score printed"
"$cabsim" replay "$dir/s.cbrec" --log "$dir/r.csv" --summary "$dir/r.json" >/dev/null 2>"$dir/err" || fail "replay: $(cat "$dir/err")"
cmp -s "$dir/s.csv" "$dir/r.csv" || fail "replay log differs"
python3 -c "
import json,sys
a=json.load(open('$dir/s.json'))['exercise']; b=json.load(open('$dir/r.json'))['exercise']
assert a['score']==b['score'] and a['events']==b['events'], 'replay scores differently'
assert 'passed' in a
" || fail "exercise result"
"$cabsim" report "$dir/s.cbrec" --out "$dir/report.html" >/dev/null 2>"$dir/err" || fail "report: $(cat "$dir/err")"
grep -q "<svg" "$dir/report.html" && grep -q "Score" "$dir/report.html" || fail "report lacks its score or plots"
! grep -v "www.w3.org/2000/svg" "$dir/report.html" | grep -q "<script src=\|<link \|https\?://" || fail "report is not self-contained"
"$cabsim" report "$dir/s.cbrec.missing" --out "$dir/x.html" >/dev/null 2>&1; [ $? -eq 2 ] || fail "a missing recording must exit 2"
echo "exercise run, replay and report: passed"
