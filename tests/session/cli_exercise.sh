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
# An exercise with a scenario object and a scripted driver; the scoring events are in the
# recording; the report as a PDF (or, without Chromium, the HTML and a note).
"$cabsim" run --fast --exercise content/exercises/obstacle.toml --inputs tests/session/drivers/obstacle_brake.csv \
  --record "$dir/o.cbrec" --summary "$dir/o.json" >"$dir/out" 2>"$dir/err" || fail "obstacle run: $(cat "$dir/err")"
grep -q "score 100, passed" "$dir/out" || fail "the braking driver does not pass the obstacle: $(cat "$dir/out")"
"$cabsim" report "$dir/o.cbrec" --out "$dir/o.pdf" >"$dir/out" 2>"$dir/err" || fail "pdf report: $(cat "$dir/err")"
[ -s "$dir/o.html" ] || fail "no HTML beside the PDF"
if command -v chromium >/dev/null; then
  [ "$(head -c 4 "$dir/o.pdf")" = "%PDF" ] || fail "no PDF: $(cat "$dir/err")"
else
  grep -q "no PDF: Chromium is not on this machine" "$dir/err" || fail "no note without chromium"
fi
echo "exercise run, replay and report: passed"
