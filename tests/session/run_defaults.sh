#!/bin/bash
# `cabsim run` with no file options writes log, summary and recording and says where.
set -u
cabsim="$1"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
"$cabsim" run --fast --duration 5 >out 2>err || { echo "FAIL: run exited $?: $(cat err)"; exit 1; }
log=$(sed -n 's/^cabsim: log *//p' out)
summary=$(sed -n 's/^cabsim: summary *//p' out)
[ -s "$log" ] && [ -s "$summary" ] || { echo "FAIL: log or summary missing: $(cat out)"; exit 1; }
head -1 "$log" | grep -q '^t,.*vehicle/x,vehicle/y,vehicle/z,vehicle/roll,vehicle/pitch,vehicle/yaw,vehicle/speed' || { echo "FAIL: log header"; exit 1; }
for key in sim_time_s wall_time_s realtime_factor tick_s external_step_s distance_m max_speed_mps final_pose; do
  grep -q "\"$key\"" "$summary" || { echo "FAIL: summary lacks $key"; exit 1; }
done
for what in vehicles scenarios exercises surfaces; do
  "$cabsim" list $what >list.json || { echo "FAIL: list $what"; exit 1; }
  grep -q '"name"' list.json || { echo "FAIL: list $what is empty"; exit 1; }
done
"$cabsim" list surfaces | grep -q '"mud"' || { echo "FAIL: no mud surface"; exit 1; }
"$cabsim" list exercises >exercises.json
grep -q '"name": *"convoy"' exercises.json && grep -q '"title": *"Slalom between cones"' exercises.json &&
  grep -q '"file": *"[^"]*content/exercises/slalom.toml"' exercises.json || { echo "FAIL: list exercises: $(head -c 400 exercises.json)"; exit 1; }
echo "run defaults and list: passed"
