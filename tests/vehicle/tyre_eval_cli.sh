#!/bin/bash
# `cabsim tyre eval` as an engineer runs it: a shipped .tir, a case table, the output table; bad
# input is one error line and exit 2, and no output file is left half written.
set -u
cabsim=$1 tyres=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
printf 'fz,kappa,alpha,gamma,phit,vx,pressure\n6000,0,0,0,0,16,260000\n6000,0.08,0,0,0,16,260000\n6000,0,-0.08,0.02,0,16,180000\n' >"$dir/cases.csv"
"$cabsim" tyre eval "$tyres/MagicFormula61_Parameters.tir" --cases "$dir/cases.csv" --out "$dir/out.csv" || fail "eval exit $?"
[ "$(head -1 "$dir/out.csv")" = "kappa,alpha,gamma,phit,vx,pressure,fx,fy,fz,mx,my,mz" ] || fail "header: $(head -1 "$dir/out.csv")"
[ "$(wc -l <"$dir/out.csv")" = 4 ] || fail "rows: $(cat "$dir/out.csv")"
# Driving slip drives, a positive slip angle's force is negative (ISO-W), rolling resistance opposes.
awk -F, 'NR==3 && !($7 > 1000) {exit 1} NR==4 && !($8 > 1000) {exit 1} NR>1 && !($11 < 0) {exit 1}' "$dir/out.csv" ||
  fail "signs: $(cat "$dir/out.csv")"
printf 'fz,kappa,alpha,gamma,phit,vx\n6000,0,0,0,0.2,16\n' >"$dir/turn.csv"
err=$("$cabsim" tyre eval "$tyres/MagicFormula61_Parameters.tir" --cases "$dir/turn.csv" --out "$dir/turn_out.csv" 2>&1 >/dev/null)
rc=$?
[ $rc = 2 ] || fail "turn slip: exit $rc"
[ "$(echo "$err" | wc -l)" = 1 ] && [[ "$err" == *"turn.csv:2:"*"turn slip is not modelled yet"* ]] || fail "turn slip: $err"
[ ! -e "$dir/turn_out.csv" ] || fail "an output was written for refused cases"
echo "tyre eval: 3 cases evaluated; turn slip refused with one line"
