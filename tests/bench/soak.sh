#!/bin/bash
# The soak (issue 22), run by hand, not by CI: one real-time `cabsim run` with everything a
# school's session has at once, for DURATION seconds (default an hour):
#   - the cab link: `cabsim cab-sim` sending $CABIN lines over UDP at 100 Hz (a drive in slow
#     circles, stopping and starting every minute), plus one damaged line (bad checksum) every
#     2 s from a second sender, which the session must drop and count;
#   - the motion link: UDP to `cabsim platform-sim`, which checks every datagram;
#   - 16 console clients on the WebSocket (tests/bench/soak_console.py): 12 reading, one of them
#     bursting over the rate limit every minute, and 4 that never read;
#   - a recording, a log (every signal, the cab link's counters too), a summary;
#   - the live display offscreen (EGL, llvmpipe), sound off (no device on a build machine).
# It samples the session's resident memory (/proc/PID/status VmRSS) every 5 s, then replays the
# recording and compares the replay's log with the live one by SHA-256, and prints a table (and
# writes soak.json and rss.csv in OUTDIR).
# Usage: tests/bench/soak.sh [BUILD/cabsim] [DURATION_S] [OUTDIR]
#   defaults: build/cabsim, 3600, a new folder under /tmp (kept, named at the end).
#   SOAK_RT_PRIORITY (default 20, the session's own default; 0: the ordinary scheduler);
#   SOAK_KEEP_LOGS=1 keeps the live and replayed CSV logs (about 600 MB an hour each).
set -u
cabsim=$(realpath "${1:-build/cabsim}")
duration="${2:-3600}"
out="${3:-$(mktemp -d /tmp/cabsim-soak.XXXXXX)}"
here=$(cd "$(dirname "$0")" && pwd)
mkdir -p "$out"
pids=()
trap 'for p in "${pids[@]}"; do kill "$p" 2>/dev/null; done' EXIT
fail() { echo "soak: $*" >&2; exit 1; }
[ -x "$cabsim" ] || fail "no cabsim at $cabsim"

base=$((20000 + RANDOM % 20000))
cab_port=$base motion_port=$((base + 1)) console_port=$((base + 2))
head -c 24 /dev/urandom | base64 | tr -d '/+=' >"$out/token"

# The cab's drive: circles at a slow speed (steer 0.35, throttle 0.25), every 60 s braked to a
# stop for 5 s and driven on, so the engine, brakes and driveline keep changing for the hour.
python3 - "$out/drive.csv" "$((duration + 30))" <<'PY'
import sys
end = int(sys.argv[2])
with open(sys.argv[1], "w") as f:
    f.write("t,steer,throttle,brake,clutch,gear,handbrake\n0,0,0,0,1,0,1\n0.5,0,0,0,0,1,0\n")
    for t in range(1, end):
        stopping = t % 60 >= 55
        f.write("%d,%.2f,%.2f,%.2f,0,1,0\n" % (t, 0.35 if t % 120 < 60 else -0.35, 0 if stopping else 0.25, 0.6 if stopping else 0))
PY

"$cabsim" platform-sim --listen "udp:127.0.0.1:$motion_port" --duration "$((duration + 25))" --report "$out/platform.json" \
  >"$out/platform.out" 2>&1 &
pids+=($!)
platform=$!
sleep 0.5

env -u CABSIM_CONSOLE_TOKEN "$cabsim" run --duration "$duration" --realtime-priority "${SOAK_RT_PRIORITY:-20}" \
  --cab-input "udp:127.0.0.1:$cab_port" --motion "udp:127.0.0.1:$motion_port" \
  --console "$console_port" --console-token-file "$out/token" \
  --display offscreen --no-sound \
  --log "$out/run.csv" --record "$out/run.cbrec" --summary "$out/run.json" \
  >"$out/run.out" 2>"$out/run.err" &
run=$!
pids+=($run)
start=$(date +%s.%N)

# Resident memory every 5 s, from the first second on.
(
  echo "t_s,rss_kib"
  while kill -0 $run 2>/dev/null; do
    rss=$(awk '/^VmRSS/ {print $2}' "/proc/$run/status" 2>/dev/null) && [ -n "$rss" ] &&
      awk -v now="$(date +%s.%N)" -v start="$start" -v rss="$rss" 'BEGIN { printf "%.1f,%d\n", now - start, rss }'
    sleep 5
  done
) >"$out/rss.csv" &
pids+=($!)

# Wait for the console, then start the cab, its damaged lines and the console clients.
for _ in $(seq 100); do grep -q 'console at' "$out/run.out" 2>/dev/null && break; sleep 0.1; done
grep -q 'console at' "$out/run.out" || fail "the session did not start: $(cat "$out/run.err")"
"$cabsim" cab-sim --to "udp:127.0.0.1:$cab_port" --csv "$out/drive.csv" --rate 100 >"$out/cab.out" 2>"$out/cab.err" &
pids+=($!)
cab=$!
python3 - "$cab_port" "$duration" "$out/bad_lines.txt" <<'PY' &
import socket, sys, time
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
n, end = 0, time.monotonic() + float(sys.argv[2])
while time.monotonic() < end:
    time.sleep(2)
    s.sendto(b"$CABIN,1,0,0,0,0,1,0002*00\r\n", ("127.0.0.1", int(sys.argv[1])))  # checksum wrong
    n += 1
    with open(sys.argv[3], "w") as f:  # as it goes: the sender is stopped with the session
        f.write("%d\n" % n)
PY
bad_sender=$!
pids+=($bad_sender)
python3 "$here/soak_console.py" "$console_port" "$out/token" --reading 12 --silent 4 --seconds "$((duration + 20))" \
  >"$out/console.json" 2>"$out/console.err" &
console=$!
pids+=($console)

wait $run
rc=$?
kill $cab $bad_sender 2>/dev/null
wait $console $platform $bad_sender 2>/dev/null
[ -s "$out/run.json" ] || fail "run exited $rc without a summary: $(cat "$out/run.err")"

"$cabsim" replay "$out/run.cbrec" --log "$out/replay.csv" --display none >"$out/replay.out" 2>"$out/replay.err"
replay_rc=$?
live_sha=$(sha256sum <"$out/run.csv" | cut -d' ' -f1)
replay_sha=$(sha256sum <"$out/replay.csv" 2>/dev/null | cut -d' ' -f1)
# The logs are about 600 MB an hour each: kept only when asked (SOAK_KEEP_LOGS=1), but for the
# header and the last row, which the figures read.
if [ "${SOAK_KEEP_LOGS:-0}" != 1 ]; then
  { head -1 "$out/run.csv"; tail -1 "$out/run.csv"; } >"$out/run_last.csv"
  rm -f "$out/run.csv" "$out/replay.csv"
else
  cp "$out/run.csv" "$out/run_last.csv"
fi

python3 - "$out" "$rc" "$replay_rc" "$live_sha" "$replay_sha" <<'PY'
import csv, json, os, sys
out, rc, replay_rc, live, replay = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4], sys.argv[5]
load = lambda name: json.load(open(os.path.join(out, name)))
s = load("run.json")
p = s.get("pacing", {})
try:
    plat = load("platform.json")
except (OSError, ValueError):
    plat = {}
try:
    con = load("console.json")
except (OSError, ValueError):
    con = {}
rows = list(csv.DictReader(open(os.path.join(out, "run_last.csv"))))
last = rows[-1] if rows else {}
try:
    bad_sent = int(open(os.path.join(out, "bad_lines.txt")).read().strip() or 0)
except OSError:
    bad_sent = 0
rss = [(float(r["t_s"]), int(r["rss_kib"])) for r in csv.DictReader(open(os.path.join(out, "rss.csv")))]
# Growth after the first minute (or the first tenth, for a short soak): a least-squares slope.
warm = min(60.0, s["sim_time_s"] / 10)
tail = [(t, k) for t, k in rss if t >= warm]
slope = 0.0
if len(tail) > 2:
    mt = sum(t for t, _ in tail) / len(tail)
    mk = sum(k for _, k in tail) / len(tail)
    slope = sum((t - mt) * (k - mk) for t, k in tail) / sum((t - mt) ** 2 for t, _ in tail)
mib = lambda kib: kib / 1024
fig = {
    "sim_time_s": s["sim_time_s"], "wall_time_s": s["wall_time_s"], "exit_code": rc,
    "stopped": s.get("stopped"), "output_lost": s.get("output_lost"),
    "rss_first_mib": mib(rss[0][1]) if rss else None,
    "rss_after_warmup_mib": mib(tail[0][1]) if tail else None,
    "rss_max_mib": mib(max(k for _, k in rss)) if rss else None,
    "rss_last_mib": mib(rss[-1][1]) if rss else None,
    "rss_growth_mib_per_h": mib(slope * 3600),
    "pacing": p,
    "cab_lines_ok": float(last.get("cab/lines_ok", "nan")), "cab_lines_bad": float(last.get("cab/lines_bad", "nan")),
    "cab_bad_lines_sent": bad_sent, "cab_seq_gaps": float(last.get("cab/seq_gaps", "nan")),
    "platform": {k: plat.get(k) for k in ("valid", "received", "length_violations", "speed_violations", "jumps", "lost", "late", "max_interval_s")},
    "console": con,
    "replay_exit_code": replay_rc, "log_sha256": live, "replay_log_sha256": replay, "replay_identical": live == replay and replay_rc == 0,
}
json.dump(fig, open(os.path.join(out, "soak.json"), "w"), indent=2)
line = lambda k, v: print("  %-34s %s" % (k, v))
print("soak: %.0f s simulated in %.0f s (exit %d)%s" % (s["sim_time_s"], s["wall_time_s"], rc, "; stopped: " + s["stopped"] if s.get("stopped") else ""))
line("resident memory, MiB", "first %.1f, after %.0f s %.1f, max %.1f, last %.1f; growth %.2f MiB/h" % (
    fig["rss_first_mib"], warm, fig["rss_after_warmup_mib"], fig["rss_max_mib"], fig["rss_last_mib"], fig["rss_growth_mib_per_h"]))
line("tick lateness (%s), ms" % p.get("unit"), "median %.3f, p99 %.3f, max %.3f (at t = %.2f s); RT priority %s" % (
    p.get("lateness_median_ms", float("nan")), p.get("lateness_p99_ms", float("nan")), p.get("lateness_max_ms", float("nan")),
    p.get("lateness_max_at_s", float("nan")), p.get("realtime_priority")))
line("", "of %s waits, %s over 1 ms, %s over 10 ms" % (p.get("waits"), p.get("late_over_1ms"), p.get("late_over_10ms")))
line("cab lines", "%d applied, %d dropped (%d damaged sent), %d sequence gaps" % (
    fig["cab_lines_ok"], fig["cab_lines_bad"], bad_sent, fig["cab_seq_gaps"]))
pl = fig["platform"]
line("motion datagrams", "%s valid of %s; %s out of length, %s over speed, %s jumps, %s lost, %s late, max gap %.1f ms" % (
    pl["valid"], pl["received"], pl["length_violations"], pl["speed_violations"], pl["jumps"], pl["lost"], pl["late"], 1000 * (pl["max_interval_s"] or 0)))
line("console (12 reading, 4 silent)", "telemetry %s Hz min, %s median; commands %s sent, %s acked, %s refused by the rate limit, %s other errors" % (
    con.get("telemetry_hz_min"), con.get("telemetry_hz_median"), con.get("commands_sent"), con.get("commands_acked"),
    con.get("commands_rate_refused"), con.get("commands_other_errors")))
line("", "%s unanswered (sent as the session closed)" % (
    (con.get("commands_sent") or 0) - (con.get("commands_acked") or 0) - (con.get("commands_rate_refused") or 0) - (con.get("commands_other_errors") or 0)))
line("console silent clients", "closed by the server after %s s" % con.get("silent_closed_by_server_after_s"))
line("replay", "identical log (sha256 %s...)" % live[:16] if fig["replay_identical"] else "DIFFERS (exit %d): live %s, replay %s" % (replay_rc, live[:16], replay[:16]))
print("  figures: %s/soak.json, memory: %s/rss.csv" % (out, out))
PY
