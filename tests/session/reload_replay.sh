#!/bin/bash
# SIGHUP during a session re-reads the vehicle and the washout tuning, applies them at the next
# step, records them, and the replay reproduces the session byte for byte.
set -u
cabsim="$1"
src="$2"
dir=$(mktemp -d)
trap 'kill $sim 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$dir/calibration"
cp "$src/calibration/platform.toml" "$src/calibration/washout.toml" "$dir/calibration/"
cd "$dir"
"$cabsim" run --duration 4 --motion "udp:127.0.0.1:$((20000 + RANDOM % 20000))" --log s.csv --record s.cbrec \
  --summary s.json >run.out 2>run.err &
sim=$!
# SIGHUP before the session has installed its handler would kill it (a loaded machine starts
# slowly): wait until /proc says the signal is caught, then a little into the session.
for _ in $(seq 100); do
  caught=$(awk '/^SigCgt:/ {print $2}' /proc/$sim/status 2>/dev/null)
  [ -n "$caught" ] && (( 0x$caught & 1 )) && break
  sleep 0.1
done
sleep 1.0
sed -i 's/rate_limit_deg_s *= *[0-9.]*/rate_limit_deg_s = 1.0/' calibration/washout.toml
kill -HUP $sim
wait $sim || fail "run exited $?: $(cat run.err)"
grep -q "reloaded motion tuning" run.err || fail "no reload of the washout tuning reported: $(cat run.err)"
"$cabsim" replay s.cbrec --log r.csv >/dev/null 2>replay.err || fail "replay: $(cat replay.err)"
cmp s.csv r.csv || fail "the replay of a reloaded session differs"
echo "reload during a session, then replay: passed"
