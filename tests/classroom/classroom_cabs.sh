#!/bin/bash
# Three cab processes in one classroom on the loopback interface, running the convoy exercise:
# the lead brakes to a stop (scripted, tests/classroom/data/lead_stops.csv) and the first
# follower's virtual driver runs into it. Each cab sees the other two (its summary and its log),
# the collision is recorded in both the lead and the follower, the convoy is scored in each, and
# each recording replays byte-identically with no network. Then two cabs claiming one id: each
# drops the other's samples with one line, counted in its summary.
set -u
cabsim="$1"
here="$(cd "$(dirname "$0")" && pwd)"
dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
. "$here/loopback_dds.sh"
domain=$(own_domain 20 80)
exercise="$here/../../content/exercises/convoy.toml"
cab() {  # cab ID SLOT [ARGS...]
  local id=$1 slot=$2; shift 2
  timeout 120 "$cabsim" run --classroom convoy-test --dds-domain $domain --cab-id "$id" --classroom-slot "$slot" \
    --classroom-cabs 3 --duration 8 --display none --exercise "$exercise" --log-signals 'peer/*' \
    --log "$dir/$id.csv" --record "$dir/$id.cbrec" --summary "$dir/$id.json" "$@" >"$dir/$id.out" 2>&1
}
cab lead 0 --inputs "$here/data/lead_stops.csv" &
cab f1 1 &
cab f2 2 &
wait
for id in lead f1 f2; do
  [ -s "$dir/$id.json" ] || fail "cab $id wrote no summary: $(tail -5 "$dir/$id.out")"
done
python3 - "$dir" <<'PY' || exit 1
import csv, json, sys
d = sys.argv[1]
cabs = ["lead", "f1", "f2"]
for me in cabs:
    s = json.load(open(f"{d}/{me}.json"))
    c = s["classroom"]
    others = sorted(x for x in cabs if x != me)
    assert c["name"] == "convoy-test" and c["cab_id"] == me, c
    assert sorted(c["peers"]) == others and c["peers_seen"] == 2, (me, c)
    assert c["samples_received"] > 400, (me, c)           # about 800 a cab: 100 Hz from each for 8 s
    assert c["samples_dropped"] == 0, (me, c)
    assert c["state_age_p99_ms"] < 1000, (me, c)
    rows = list(csv.DictReader(open(f"{d}/{me}.csv")))
    header = list(rows[0].keys())
    assert header.index("classroom/peers") < header.index(f"peer/{others[0]}/x"), "peer/* after the standard columns"
    for o in others:
        xs = [float(r[f"peer/{o}/x"]) for r in rows[100:]]
        assert max(xs) - min(xs) > 10, f"{me}'s log does not show {o} driving: {min(xs)}..{max(xs)}"
        assert rows[-1][f"peer/{o}/stale"] == "0", (me, o)
    assert rows[-1]["classroom/peers"] == "2", me
    ex = s["exercise"]
    assert ex["title"] == "Convoy on the road loop", ex
    print(me, "score", ex["score"], "collisions", c["collisions"], [e["what"] for e in ex["events"]])
for me in ["lead", "f1"]:  # the lead was hit from behind, f1 ran into it: both feel and score it
    s = json.load(open(f"{d}/{me}.json"))
    assert s["classroom"]["collisions"] >= 1, (me, s["classroom"])
    whats = [e["what"] for e in s["exercise"]["events"]]
    assert "touched another cab of the convoy" in whats, (me, whats)
    assert s["exercise"]["score"] < 100, me
f1 = json.load(open(f"{d}/f1.json"))
assert any(e["what"] == "closer than 8 m to the vehicle ahead" for e in f1["exercise"]["events"]), "f1 closed up"
PY
unset CYCLONEDDS_URI
for id in lead f1 f2; do
  "$cabsim" replay "$dir/$id.cbrec" --log "$dir/$id.replay.csv" >"$dir/$id.replay.out" 2>&1 ||
    fail "replay of $id: $(tail -3 "$dir/$id.replay.out")"
  cmp -s "$dir/$id.csv" "$dir/$id.replay.csv" || fail "the replay of $id's recording differs from its log"
done
. "$here/loopback_dds.sh"
for n in 1 2; do
  # In real time (2 s), not --fast: a fast session of 3 s ends in 25 ms, before discovery has
  # found the other twin, and then neither has a sample to drop (it failed now and then in CI).
  timeout 60 "$cabsim" run --classroom twins --dds-domain $domain --cab-id twin --classroom-slot $n --classroom-cabs 1 \
    --duration 2 --display none --summary "$dir/twin$n.json" >"$dir/twin$n.out" 2>&1 &
done
wait
for n in 1 2; do
  python3 -c "import json,sys; c=json.load(open(sys.argv[1]))['classroom']; sys.exit(0 if c['samples_received'] == 0 else 1)" \
    "$dir/twin$n.json" || fail "twin $n applied samples of a cab with its own id"
done
dropped=$(cat "$dir"/twin*.out | grep -c "dropped a sample of cab 'twin': another cab claims this cab's id")
[ "$dropped" -ge 1 ] || fail "no twin said it dropped the other's samples: $(cat "$dir"/twin*.out)"
echo "three cabs in a classroom, a collision felt by both, the convoy scored, replays identical: passed"
