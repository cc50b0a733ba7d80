#!/bin/bash
# Resident memory over a one-hour simulated session (--fast): RSS after the first simulated
# minute and at the end. Prints JSON. Usage: memory_hour.sh build/cabsim [duration_s]
set -euo pipefail
cabsim="$1"
duration="${2:-3600}"
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$cabsim" run --fast --duration "$duration" --log /dev/null --record "$dir/s.cbrec" --summary "$dir/s.json" >/dev/null &
pid=$!
rss() { awk '/VmRSS/ {print $2}' "/proc/$pid/status" 2>/dev/null || echo 0; }
# The session's RTF is ~100+: one simulated minute passes in well under a second; sample after 1.5 s.
sleep 1.5
first=$(rss)
peak=$first
while kill -0 $pid 2>/dev/null; do
  now=$(rss)
  [ "${now:-0}" -gt "$peak" ] && peak=$now
  last=$now
  sleep 0.5
done
wait $pid
sim=$(python3 -c "import json;print(json.load(open('$dir/s.json'))['sim_time_s'])" 2>/dev/null || echo "$duration")
echo "{\"sim_time_s\": $sim, \"rss_after_first_minute_kib\": $first, \"rss_peak_kib\": $peak, \"rss_last_sample_kib\": ${last:-0}, \"growth_mib\": $(( (peak - first) / 1024 )), \"recording_bytes\": $(stat -c %s "$dir/s.cbrec")}"
