#!/bin/bash
# The instructor station end to end on loopback: `cabsim classroom` and two real-time cabs
# (`cabsim run --classroom`, cab a with its own console, on every interface). GET /api/classroom lists both (with
# their trainee where `run --trainee` exists, and cab a's console address); a pause sent over the
# station's WebSocket reaches cab a (the station shows it paused, its log says so) and a resume
# undoes it; cab b killed with SIGKILL turns stale, then leaves the roster; the station ends
# cleanly on SIGTERM (exit 0) and after --duration. Bad options: one clear error, exit 2.
# Usage: station_cli.sh CABSIM
set -u
CABSIM=$1
DIR=$(mktemp -d)
. "$(dirname "$0")/loopback_dds.sh"
DOMAIN=$(own_domain 100 60)
ROOM=station-cli
TOKEN=station-cli-token-0123
export CABSIM_CONSOLE_TOKEN=$TOKEN
PIDS=()
cleanup() {
  for p in "${PIDS[@]}"; do kill -9 "$p" 2>/dev/null; done
  rm -rf "$DIR"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$DIR"/*.err "$DIR"/*.out; do echo "--- $f"; tail -20 "$f"; done; exit 1; }
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }

# Bad input: one line, exit 2.
"$CABSIM" classroom --classroom 'a*b' --console 0 --duration 1 >"$DIR/bad.out" 2>"$DIR/bad.err"
[ $? -eq 2 ] || fail "a wildcard classroom name is not refused with exit 2"
grep -q "classroom name" "$DIR/bad.err" || fail "the refusal does not say what is wrong"
"$CABSIM" classroom --classroom x --console 0 --dds-domain 300 >/dev/null 2>"$DIR/bad2.err"
[ $? -eq 2 ] || fail "--dds-domain 300 is not refused"
"$CABSIM" classroom --classroom x --console 0 --dds-domain $DOMAIN --scenario "$DIR/nope.toml" >/dev/null 2>"$DIR/bad3.err"
[ $? -eq 2 ] || fail "a --scenario that does not exist is not refused"
grep -q "nope.toml" "$DIR/bad3.err" || fail "the refusal of --scenario does not name the file"

"$CABSIM" classroom --classroom $ROOM --dds-domain $DOMAIN --console 0 >"$DIR/station.out" 2>"$DIR/station.err" &
STATION=$!
PIDS+=($STATION)
for _ in $(seq 100); do grep -q "classroom station at" "$DIR/station.out" && break; sleep 0.1; done
PORT=$(sed -n 's|.*station at http://127.0.0.1:\([0-9]*\)/.*|\1|p' "$DIR/station.out")
[ -n "$PORT" ] || fail "the station did not print its address"
grep -q "token from CABSIM_CONSOLE_TOKEN" "$DIR/station.out" || fail "the station does not say where its token came from"
grep -q "$TOKEN" "$DIR/station.out" && fail "the station printed a token the user gave"
api() { curl -s -H "Authorization: Bearer $TOKEN" "http://127.0.0.1:$PORT$1"; }
[ "$(curl -s -o /dev/null -w '%{http_code}' "http://127.0.0.1:$PORT/api/classroom")" = 401 ] || fail "no token: not 401"
[ "$(api /api/classroom | jq '.cabs | length')" = 0 ] || fail "an empty classroom lists cabs"
curl -s "http://127.0.0.1:$PORT/?token=$TOKEN" | grep -q "instructor station" || fail "the station's page is not served"

TRAINEE_A=() TRAINEE_B=()
if "$CABSIM" run --help 2>/dev/null | grep -q -- "--trainee"; then
  TRAINEE_A=(--trainee "Pte. Anna A") TRAINEE_B=(--trainee "Pte. Bert B")
fi
CONSOLE_A=$(free_port)
run_cab() {  # ID, more options...
  local id=$1; shift
  "$CABSIM" run --headless --classroom $ROOM --dds-domain $DOMAIN --cab-id "$id" --duration 600 \
    --log "$DIR/$id.csv" --summary "$DIR/$id.json" --record "$DIR/$id.cbrec" "$@" >"$DIR/$id.out" 2>"$DIR/$id.err" &
  PIDS+=($!)
}
run_cab a --classroom-slot 0 --console "$CONSOLE_A" --console-bind 0.0.0.0 "${TRAINEE_A[@]}"
CAB_A=${PIDS[-1]}
run_cab b --classroom-slot 1 "${TRAINEE_B[@]}"
CAB_B=${PIDS[-1]}

# Both cabs listed, cab a with its console's address (the console part annotates it after the
# classroom part attached: the record re-read every second carries it); bound to every
# interface, the address names the cab's host.
ok=0
for _ in $(seq 150); do
  R=$(api /api/classroom)
  if [ "$(echo "$R" | jq '[.cabs[] | select(.stale == false)] | length')" = 2 ] &&
     [ "$(echo "$R" | jq -r '.cabs[] | select(.id == "a") | .console_url')" = "http://$(hostname):$CONSOLE_A/" ]; then ok=1; break; fi
  sleep 0.2
done
[ $ok = 1 ] || fail "the station does not list both cabs with cab a's console: $R"
echo "$R" | jq -e '.cabs | map(.id) == ["a", "b"]' >/dev/null || fail "the cabs are not a and b: $R"
echo "$R" | jq -e '.cabs[0] | has("trainee") and has("vehicle") and has("exercise") and has("state") and has("time_s") and has("x") and has("y") and has("yaw") and has("speed") and has("score") and has("alarms") and has("stale")' >/dev/null ||
  fail "a cab lacks a key of the contract: $R"
[ "$(echo "$R" | jq -r '.cabs[] | select(.id == "b") | .console_url')" = "" ] || fail "cab b has no console, yet a console_url"
echo "$R" | jq -e '.cabs[] | select(.id == "a") | .vehicle != "" and .state == "running"' >/dev/null || fail "cab a: $R"
if [ ${#TRAINEE_A[@]} -gt 0 ]; then
  [ "$(echo "$R" | jq -r '.cabs[] | select(.id == "a") | .trainee')" = "Pte. Anna A" ] || fail "cab a's trainee: $R"
  [ "$(echo "$R" | jq -r '.cabs[] | select(.id == "b") | .trainee')" = "Pte. Bert B" ] || fail "cab b's trainee: $R"
else
  echo "note: this cabsim run has no --trainee: the trainee check is skipped"
fi

# A pause to cab a over the station's WebSocket: acknowledged, and cab a goes paused (its record
# says so); cab b goes on. Then resume.
ws_command() {  # JSON command: prints the reply
  python3 - "$PORT" "$TOKEN" "$1" <<'EOF'
import base64, json, os, socket, struct, sys
port, token, cmd = int(sys.argv[1]), sys.argv[2], sys.argv[3]
s = socket.create_connection(("127.0.0.1", port), timeout=5)
key = base64.b64encode(os.urandom(16)).decode()
s.sendall(("GET /ws?token=%s HTTP/1.1\r\nHost: 127.0.0.1:%d\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
           "Sec-WebSocket-Key: %s\r\nSec-WebSocket-Version: 13\r\n\r\n" % (token, port, key)).encode())
buf = b""
while b"\r\n\r\n" not in buf: buf += s.recv(4096)
head, buf = buf.split(b"\r\n\r\n", 1)
assert b" 101 " in head.split(b"\r\n")[0], head
def frame():
    global buf
    while True:
        if len(buf) >= 2:
            n, off = buf[1] & 127, 2
            if n == 126: n, off = struct.unpack(">H", buf[2:4])[0], 4
            elif n == 127: n, off = struct.unpack(">Q", buf[2:10])[0], 10
            if len(buf) >= off + n:
                data, buf = buf[off:off + n], buf[off + n:]
                return data
        buf += s.recv(65536)
payload, mask = cmd.encode(), os.urandom(4)
hdr = bytes([0x81, 0x80 | len(payload)]) if len(payload) < 126 else bytes([0x81, 0xFE]) + struct.pack(">H", len(payload))
s.sendall(hdr + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))
while True:
    m = json.loads(frame())
    if m.get("type") in ("ack", "error"):
        print(json.dumps(m)); break
EOF
}
REPLY=$(ws_command '{"cmd": "classroom", "action": "pause", "cab": "a"}')
echo "$REPLY" | jq -e '.type == "ack" and .action == "pause" and .cab == "a"' >/dev/null || fail "pause not acknowledged: $REPLY"
REPLY=$(ws_command '{"cmd": "classroom", "action": "pause", "cab": "nobody"}')
echo "$REPLY" | jq -e '.type == "error" and (.error | contains("no cab '"'"'nobody'"'"'"))' >/dev/null || fail "an unknown cab is not refused: $REPLY"
ok=0
for _ in $(seq 50); do
  R=$(api /api/classroom)
  [ "$(echo "$R" | jq -r '.cabs[] | select(.id == "a") | .state')" = paused ] && ok=1 && break
  sleep 0.1
done
[ $ok = 1 ] || fail "cab a does not show paused on the station: $R"
grep -q "instructor station: pause" "$DIR/a.err" || fail "cab a's log does not show the station's pause"
[ "$(echo "$R" | jq -r '.cabs[] | select(.id == "b") | .state')" = running ] || fail "cab b was paused too: $R"
TA=$(api /api/classroom | jq '.cabs[] | select(.id == "a") | .time_s'); sleep 1
TB=$(api /api/classroom | jq '.cabs[] | select(.id == "a") | .time_s')
[ "$TA" = "$TB" ] || fail "cab a's simulation time goes on while paused ($TA, then $TB)"
REPLY=$(ws_command '{"cmd": "classroom", "action": "resume", "cab": "*"}')
echo "$REPLY" | jq -e '.type == "ack"' >/dev/null || fail "resume not acknowledged: $REPLY"
ok=0
for _ in $(seq 50); do
  [ "$(api /api/classroom | jq -r '.cabs[] | select(.id == "a") | .state')" = running ] && ok=1 && break
  sleep 0.1
done
[ $ok = 1 ] || fail "cab a does not run again after resume"

# Cab b killed: stale within about a second (2 s allowed), off the roster after 5 s (7 s allowed).
{ kill -9 $CAB_B; wait $CAB_B; } 2>/dev/null
KILLED=$(date +%s.%N)
ok=0
for _ in $(seq 40); do
  R=$(api /api/classroom)
  [ "$(echo "$R" | jq -r '.cabs[] | select(.id == "b") | .stale')" = true ] && ok=1 && break
  sleep 0.05
done
STALE_AFTER=$(echo "$(date +%s.%N) - $KILLED" | bc)
[ $ok = 1 ] || fail "killed cab b is not stale: $R"
echo "$R" | jq -e '.cabs[] | select(.id == "b") | .link == "stale" and (.alarms | index("link_lost"))' >/dev/null || fail "stale cab b: $R"
echo "$R" | jq -e '.cabs[] | select(.id == "a") | .stale == false' >/dev/null || fail "cab a went stale with b: $R"
awk "BEGIN { exit !($STALE_AFTER >= 0.9 && $STALE_AFTER <= 2.5) }" || fail "stale after $STALE_AFTER s (1 s expected)"
ok=0
for _ in $(seq 80); do
  R=$(api /api/classroom)
  [ "$(echo "$R" | jq '[.cabs[] | select(.id == "b")] | length')" = 0 ] && ok=1 && break
  sleep 0.1
done
GONE_AFTER=$(echo "$(date +%s.%N) - $KILLED" | bc)
[ $ok = 1 ] || fail "killed cab b is still listed: $R"
awk "BEGIN { exit !($GONE_AFTER >= 4.9 && $GONE_AFTER <= 7.0) }" || fail "gone after $GONE_AFTER s (5 s expected)"
echo "$R" | jq -e '.cabs | map(.id) == ["a"]' >/dev/null || fail "cab a left with b: $R"
echo "killed cab b: stale after $STALE_AFTER s, gone after $GONE_AFTER s"

# A cab that leaves the road (scripted: full left from the start) shows the off_route alarm.
run_cab c --classroom-slot 2 --inputs "$(dirname "$0")/data/off_route.csv"
ok=0
for _ in $(seq 150); do
  R=$(api /api/classroom)
  echo "$R" | jq -e '.cabs[] | select(.id == "c") | .alarms | index("off_route")' >/dev/null && ok=1 && break
  sleep 0.1
done
[ $ok = 1 ] || fail "cab c off the road has no off_route alarm: $R"
echo "$R" | jq -e '.cabs[] | select(.id == "a") | (.alarms | index("off_route")) == null' >/dev/null || fail "cab a on the road is off route: $R"
echo "cab c off the road: off_route on the station"

# The station ends cleanly on SIGTERM; cab a's own session too (its summary written).
kill -TERM $STATION
wait $STATION
RC=$?
[ $RC = 0 ] || fail "the station's exit status on SIGTERM is $RC"
grep -q "station stopped" "$DIR/station.out" || fail "the station did not say it stopped"
kill -TERM $CAB_A
wait $CAB_A
[ -s "$DIR/a.json" ] || fail "cab a wrote no summary"

# --duration: runs that long, then exit 0.
START=$(date +%s.%N)
"$CABSIM" classroom --classroom $ROOM --dds-domain $DOMAIN --console 0 --duration 1 >"$DIR/dur.out" 2>"$DIR/dur.err" || fail "--duration 1: exit $?"
TOOK=$(echo "$(date +%s.%N) - $START" | bc)
awk "BEGIN { exit !($TOOK >= 1.0 && $TOOK < 10.0) }" || fail "--duration 1 took $TOOK s"
echo "PASS"
