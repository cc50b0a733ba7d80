#!/usr/bin/env bash
# cabsim run --dis on loopback beside another simulator (dis_peer.py): the cab's Entity State PDUs
# are captured into a pcap file and read by Wireshark's DIS dissector (tshark): no malformed
# packet, and the fields cabsim meant (protocol version, exercise, entity id, entity type, the
# location against the cab's own log). The other simulator's entity becomes a remote vehicle of
# the cab's session, its bad datagrams are dropped and counted by reason, and the recording
# replays byte-identically without the network.
set -u
cabsim="$1"
here="$(cd "$(dirname "$0")" && pwd)"
dir="$(mktemp -d)"
trap 'rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
command -v tshark >/dev/null || fail "tshark is not installed (scripts/setup.sh installs it)"
# A build that leaves the render room out has no --display (.ci/run's skipped-rooms build runs this).
quiet=()
"$cabsim" run --help | grep -q -- '--display ' && quiet=(--display none)

port=$((20000 + RANDOM % 20000))
python3 "$here/dis_peer.py" --port $port --pcap "$dir/cab.pcap" --seconds 5 --exercise 3 --report "$dir/peer.json" \
  >"$dir/peer.out" 2>&1 &
peer=$!
sleep 0.3
timeout 60 "$cabsim" run --duration 8 "${quiet[@]}" --dis udp:127.0.0.1:$port --dis-exercise 3 --dis-site 11 \
  --dis-app 22 --dis-position-threshold 0.02 --dis-orientation-threshold 0.5 --log "$dir/run.csv" --record "$dir/run.cbrec" --summary "$dir/run.json" \
  >"$dir/run.out" 2>&1 || fail "cabsim run: $(tail -5 "$dir/run.out")"
wait $peer || fail "dis_peer.py: $(tail -5 "$dir/peer.out")"

malformed=$(tshark -r "$dir/cab.pcap" -d udp.port==$port,dis -Y '_ws.malformed || _ws.expert.severity >= warning' 2>/dev/null | wc -l)
[ "$malformed" = 0 ] || fail "tshark marks $malformed packets malformed or warns: $(tshark -r "$dir/cab.pcap" -d udp.port==$port,dis -Y '_ws.malformed || _ws.expert.severity >= warning' | head -3)"
tshark -r "$dir/cab.pcap" -d udp.port==$port,dis -T fields -E separator=, -E occurrence=f \
  -e dis.proto_ver -e dis.exer_id -e dis.pdu_type -e dis.proto_fam -e dis.pdu_length \
  -e dis.entity_id_site -e dis.entity_id_application -e dis.entity_id_entity -e dis.force_id \
  -e dis.entityKind -e dis.entityDomain -e dis.country -e dis.category.land -e dis.subcategory -e dis.specific \
  -e dis.entity_location.x -e dis.entity_location.y -e dis.entity_location.z -e dis.entity_marking -e dis.timestamp -e dis.appearance \
  >"$dir/fields.csv" 2>"$dir/tshark.err" || fail "tshark: $(cat "$dir/tshark.err")"

"$cabsim" replay "$dir/run.cbrec" --log "$dir/replay.csv" --summary "$dir/replay.json" >"$dir/replay.out" 2>&1 \
  || fail "cabsim replay: $(tail -5 "$dir/replay.out")"
cmp -s "$dir/run.csv" "$dir/replay.csv" || fail "the replay's log differs from the run's"

python3 - "$dir" <<'PY' || exit 1
import csv, json, struct, sys
d = sys.argv[1]
run = json.load(open(f"{d}/run.json"))["dis"]
peer = json.load(open(f"{d}/peer.json"))
rows = [r for r in csv.reader(open(f"{d}/fields.csv")) if r]
assert len(rows) >= 3, f"{len(rows)} PDUs captured"
# Every captured PDU is the cab's (the peer sends elsewhere); those the cab sent after the peer
# stopped listening came back to the cab's own socket, which ignored them as its own (as it
# ignored the peer's PDU of another exercise).
assert len(rows) + run["pdus_ignored"] - peer["other_exercise"] == run["pdus_sent"], (len(rows), run)
log = list(csv.DictReader(open(f"{d}/run.csv")))
times = [float(r["t"]) for r in log]
for r in rows:
    ver, ex, typ, fam, length, site, app, ent, force, kind, dom, country, cat, sub, spec, x, y, z, marking, ts, power = r
    assert (ver, ex, typ, fam, length) == ("7", "3", "1", "1", "144"), r
    assert (site, app, ent, force) == ("11", "22", "1", "1"), r
    # The default scenario's light utility vehicle (HMMWV class): 1.1.225.6.1.1, SISO-REF-010.
    assert (kind, dom, country, cat, sub, spec) == ("1", "1", "225", "6", "1", "1"), r
    assert marking == "CABSIM", r
    # The location against the log at the PDU's timestamp (relative, past the hour, which
    # Wireshark gives in seconds): at the default geo-reference 0 N 0 E 0 m, ECEF is
    # (6378137 + z, x, y) of the map.
    t = float(ts)
    row = min(log, key=lambda r: abs(float(r["t"]) - t))
    assert abs(float(row["t"]) - t) < 0.006, (t, row["t"])
    want = (6378137.0 + float(row["vehicle/z"]), float(row["vehicle/x"]), float(row["vehicle/y"]))
    got = (float(x), float(y), float(z))
    assert max(abs(a - b) for a, b in zip(want, got)) < 0.01, (t, want, got)
# The land platform appearance: the engine runs (power plant on, bit 22) in the virtual driver's laps.
assert any(int(r[20], 0) & (1 << 22) for r in rows), [r[20] for r in rows]
# The heartbeat: no gap between PDUs longer than 5 s.
stamps = sorted(float(r[19]) for r in rows)
assert max(b - a for a, b in zip(stamps, stamps[1:])) <= 5.01, stamps

# What the peer sent: its entity seen, the bad ones dropped by reason, the other exercise ignored.
assert run["entities_seen"] == 1, run
assert run["pdus_received"] == peer["good"], (run, peer)
assert run["dropped"] == peer["bad"], (run["dropped"], peer["bad"])
assert run["pdus_dropped"] == sum(peer["bad"].values()), run
assert run["pdus_ignored"] >= 1, run
assert run["send_errors"] == 0, run
# The entity's signals appear when it does (not in the log, which is fixed at the start): the
# summary has where it was last; the standard columns count.
[e] = run["entities"]
assert e["id"] == [5, 6, 7] and e["vehicle"] == "truck_6x6" and e["marking"] == "OPFOR 1", e
assert e["pdus"] == peer["good"] and e["in_world"], e
# The peer's last PDU put it at 30 + 5 (good - 1) 0.2 m east, 40 m north; dead-reckoned on at
# 5 m/s (DRM 2) for the 2.5 s or so the cab ran on, held after 6 s.
last_x = 30.0 + 5.0 * 0.2 * (peer["good"] - 1)
assert last_x + 3.0 < e["x"] < last_x + 30.0 + 0.01, (e, last_x)
assert abs(e["y"] - 40.0) < 0.01 and abs(e["z"] - 1.0) < 0.01, e
assert max(int(r["dis/entities"]) for r in log) == 1
assert log[-1]["dis/pdus_dropped"] == str(run["pdus_dropped"]), log[-1]["dis/pdus_dropped"]
assert log[-1]["dis/pdus_received"] == str(run["pdus_received"]), log[-1]["dis/pdus_received"]
replay = json.load(open(f"{d}/replay.json"))["dis"]
for k in ("entities_seen", "pdus_received", "pdus_dropped", "dropped", "pdus_ignored", "entities"):
    assert replay[k] == run[k], (k, replay[k], run[k])
assert "pdus_sent" not in replay, "a replay sends nothing"
print("dis: %d PDUs captured and dissected; received %d, dropped %s" % (len(rows), run["pdus_received"], run["dropped"]))
PY
# A truck standing 30 m ahead on the cab's road (another simulator's static entity): the cab's
# body hits its kinematic body and stops short of it (without the body it would drive through).
python3 "$here/dis_peer.py" --port $port --pcap "$dir/hit.pcap" --seconds 7 --exercise 3 --report "$dir/hit_peer.json" \
  --obstacle-ahead 30 >"$dir/hit_peer.out" 2>&1 &
peer=$!
sleep 0.3
timeout 60 "$cabsim" run --duration 9 "${quiet[@]}" --dis udp:127.0.0.1:$port --dis-exercise 3 --log "$dir/hit.csv" \
  --record "$dir/hit.cbrec" --summary "$dir/hit.json" >"$dir/hit.out" 2>&1 || fail "cabsim run (the truck ahead): $(tail -5 "$dir/hit.out")"
wait $peer || fail "dis_peer.py --obstacle-ahead: $(tail -5 "$dir/hit_peer.out")"
"$cabsim" replay "$dir/hit.cbrec" --log "$dir/hit_replay.csv" >"$dir/hit_replay.out" 2>&1 || fail "replay: $(tail -3 "$dir/hit_replay.out")"
cmp -s "$dir/hit.csv" "$dir/hit_replay.csv" || fail "the replay of the hit differs from its run"
python3 - "$dir" <<'PY' || exit 1
import csv, json, sys
d = sys.argv[1]
peer = json.load(open(f"{d}/hit_peer.json"))
run = json.load(open(f"{d}/hit.json"))["dis"]
assert run["entities"][0]["vehicle"] == "truck_6x6" and run["entities"][0]["in_world"], run["entities"]
log = list(csv.DictReader(open(f"{d}/hit.csv")))
xs = [float(r["vehicle/x"]) for r in log]
impulse = max(float(r["vehicle/impact_impulse_ns"]) for r in log)
# The truck's box (content/vehicles/truck_6x6.toml: 6.9 m long, 0.2 m forward) ends 3.25 m
# behind its centre: the cab's CG stays behind that, and it drove on at 12 m/s until then.
assert max(xs) < peer["x"] - 3.25, f"the cab reached x = {max(xs):.1f} m, the truck stands at {peer['x']:.1f} m"
assert max(float(r["vehicle/speed"]) for r in log) > 8.0
assert abs(float(log[-1]["vehicle/speed"])) < 0.5, log[-1]["vehicle/speed"]
assert max(xs) > peer["x"] - 12.0, f"the cab stopped at {max(xs):.1f} m, far before the truck at {peer['x']:.1f} m"
assert impulse > 100.0, f"no hit felt: impact impulse at most {impulse:.1f} N s"
print("dis: the cab hit the DIS truck at x = %.1f m (truck at %.1f m), impulse %.0f N s" % (max(xs), peer["x"], impulse))
PY

# Bad options: one line naming the option and what it takes.
for bad in "--dis tcp:127.0.0.1:3000" "--dis udp:127.0.0.1:0" "--dis udp:nohost:3000" "--dis udp:127.0.0.1" \
           "--dis udp:127.0.0.1:3000 --dis-exercise 0" "--dis udp:127.0.0.1:3000 --dis-site 70000" \
           "--dis udp:127.0.0.1:3000 --dis-heartbeat 0"; do
  # shellcheck disable=SC2086
  if "$cabsim" run --fast --duration 0.1 "${quiet[@]}" $bad --log "$dir/x.csv" >"$dir/bad.out" 2>&1; then
    fail "cabsim run $bad succeeded"
  fi
  opt=$(echo "$bad" | awk '{print $(NF-1)}')
  grep -q -- "$opt" "$dir/bad.out" || fail "cabsim run $bad: the error does not name $opt: $(cat "$dir/bad.out")"
done
echo "dis_cli: ok"
