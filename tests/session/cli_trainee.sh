#!/bin/bash
# --trainee on run: kept in the recording's header, in the summary of the run and of its replay,
# named (HTML-escaped) at the top of the report; without it the summary's trainee is null and
# nothing is said; a bad name is one error line naming the option and the rule.
set -u
cabsim="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
source "$(dirname "$0")/../common/expect_error.sh"  # fail, expect_error

name='Pte. Jan Novák <&>'
"$cabsim" run --fast --exercise content/exercises/slope_start.toml --duration 2 --trainee "$name" --log "$dir/s.csv" \
  --record "$dir/s.cbrec" --summary "$dir/s.json" >/dev/null 2>"$dir/err" || fail "run --trainee: $(cat "$dir/err")"
"$cabsim" replay "$dir/s.cbrec" --log "$dir/r.csv" --summary "$dir/r.json" >/dev/null 2>"$dir/err" ||
  fail "replay: $(cat "$dir/err")"
cmp -s "$dir/s.csv" "$dir/r.csv" || fail "the replay's log differs"
"$cabsim" run --fast --duration 1 --log "$dir/n.csv" --record "$dir/n.cbrec" --summary "$dir/n.json" >/dev/null 2>"$dir/err" ||
  fail "run without --trainee: $(cat "$dir/err")"
python3 - "$dir" "$name" <<'EOF' || fail "the trainee in the summaries or the recording"
import json, struct, sys
d, name = sys.argv[1], sys.argv[2]
def header(path):  # the first chunk: u32 type (1: header) | u32 length | JSON
    b = open(path, 'rb').read()
    assert b[:8] == b'CBREC001'
    kind, length = struct.unpack('<II', b[8:16])
    assert kind == 1
    return json.loads(b[16:16 + length])
assert header(d + '/s.cbrec')['trainee'] == name, 'recording header'
assert json.load(open(d + '/s.json'))['trainee'] == name, 'run summary'
assert json.load(open(d + '/r.json'))['trainee'] == name, 'replay summary (from the recording)'
assert 'trainee' not in header(d + '/n.cbrec'), 'a header key without --trainee'
n = json.load(open(d + '/n.json'))
assert 'trainee' in n and n['trainee'] is None, 'the summary without --trainee: null'
EOF
"$cabsim" report "$dir/s.cbrec" --out "$dir/report.html" >/dev/null 2>"$dir/err" || fail "report: $(cat "$dir/err")"
grep -qF "Trainee: <b>Pte. Jan Novák &lt;&amp;&gt;</b>" "$dir/report.html" || fail "the report does not name the trainee escaped"
! grep -qF "$name" "$dir/report.html" || fail "the report holds the trainee's name unescaped"
"$cabsim" run --fast --exercise content/exercises/slope_start.toml --duration 1 --record "$dir/x.cbrec" \
  --summary "$dir/x.json" --log "$dir/x.csv" >/dev/null 2>"$dir/err" || fail "exercise run without --trainee: $(cat "$dir/err")"
"$cabsim" report "$dir/x.cbrec" --out "$dir/x.html" >/dev/null 2>"$dir/err" || fail "report: $(cat "$dir/err")"
! grep -q "Trainee" "$dir/x.html" || fail "a report without a trainee names one"

rule="a name is 1 to 64 characters of UTF-8 without control characters"
expect_error "cabsim: error: --trainee: a control character at character 4 ($rule)" \
  run --fast --duration 1 --trainee "$(printf 'Jan\033[2J')"
expect_error "cabsim: error: --trainee: empty ($rule)" run --fast --duration 1 --trainee ''
expect_error "cabsim: error: --trainee: 65 characters ($rule)" run --fast --duration 1 --trainee "$(printf 'é%.0s' {1..65})"
expect_error "cabsim: error: --trainee: not valid UTF-8 at byte 4 ($rule)" run --fast --duration 1 --trainee "$(printf 'Jan\377')"
"$cabsim" run --fast --duration 0.1 --trainee "$(printf 'ř%.0s' {1..64})" --log "$dir/l.csv" --record "$dir/l.cbrec" \
  --summary "$dir/l.json" >/dev/null 2>"$dir/err" || fail "64 characters (128 bytes) refused: $(cat "$dir/err")"
echo "trainee: passed"
