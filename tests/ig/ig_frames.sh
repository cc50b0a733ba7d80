#!/bin/bash
# A host cab in real time on loopback DDS writing its own frames (run --frames), and four image
# generators (cabsim ig), one per screen of calibration/cab.toml, offscreen with --frames: every
# IG writes the same simulation times (frame-synchronous), and each IG's frame of a time is the
# host's frame of that screen and time to within a mean absolute difference of 2.0 (of 255) with
# under 0.1 % of pixels off by more than 32 (measured: mean 0.02 to 1.49, pixels off 0 to 0.013 %;
# not traced to its cause: the likely one is the terrain's ROAM refinement, made for the IG's one
# channel and from the frames that IG drew rather than the host's four; no edge moves). A frame against the host's frame
# 1 s earlier fails that (mean 2.3, 0.4 to 2.4 % of pixels off), so the comparison can fail.
# Then the weather: the cab's exercise turns night fog into clear noon and the IG follows; and
# the scenario's objects: the obstacle exercise's barrier appears on the IG when the cab's does;
# and the other cabs: the lead ahead of a follower on the follower's IG as on its own frames.
# Then bad options: one clear error each.
set -u
cabsim="$1"
here="$(cd "$(dirname "$0")" && pwd)"
dir=$(mktemp -d)
trap 'kill $(jobs -p) 2>/dev/null; rm -rf "$dir"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
. "$(dirname "$0")/../classroom/loopback_dds.sh"
domain=$(own_domain 220 13)
every=25
# One IG of one screen and a host cab running an exercise (frames every 50 steps into
# $dir/hostX and $dir/igX): host_and_ig CLASSROOM SCREEN DURATION EXERCISE X
host_and_ig() {
  timeout 120 "$cabsim" ig --classroom "$1" --dds-domain $domain --cab host --screen "$2" --frames "$dir/ig$5" \
    --frame-every 50 >"$dir/ig$5.out" 2>&1 &
  sleep 3
  timeout 120 "$cabsim" run --classroom "$1" --dds-domain $domain --cab-id host --duration "$3" --display none \
    --exercise "$4" --frames "$dir/host$5" --frame-every 50 >"$dir/host$5.out" 2>&1 || fail "host $1: $(tail -3 "$dir/host$5.out")"
  wait
}
screens="left front_left front_right right"
for s in $screens; do
  timeout 120 "$cabsim" ig --classroom ig-test --dds-domain $domain --cab host --screen "$s" --frames "$dir/ig_$s" \
    --frame-every $every >"$dir/ig_$s.out" 2>&1 &
done
sleep 3  # the IGs join first; a late one would still get the cab's session record (transient local)
timeout 120 "$cabsim" run --classroom ig-test --dds-domain $domain --cab-id host --duration 4 --display none \
  --frames "$dir/host" --frame-every $every --summary "$dir/host.json" >"$dir/host.out" 2>&1 ||
  fail "host: $(tail -3 "$dir/host.out")"
wait
for s in $screens; do
  grep -q "frames of cab 'host'" "$dir/ig_$s.out" || fail "ig $s: $(tail -3 "$dir/ig_$s.out")"
done
python3 - "$dir" "$here/pngdiff.py" $every $screens <<'PY' || exit 1
import os, sys
d, every, screens = sys.argv[1], int(sys.argv[3]), sys.argv[4:]
sys.path.insert(0, os.path.dirname(sys.argv[2]))
import pngdiff
host = sorted(f for f in os.listdir(f"{d}/host") if f.endswith(".png"))
frames = len(host) // len(screens)
assert frames == 4 * 100 // every, f"host wrote {frames} frames"
times = {}
for s in screens:
    names = sorted(f for f in os.listdir(f"{d}/ig_{s}"))
    times[s] = [n[len("frame_t"):-len("_" + s + ".png")] for n in names]
    # From its first sample on, every Nth up to the host's last: none skipped (an IG still starting
    # when the host began misses the first ones: the entity states are volatile).
    steps = [round(float(t) * 100) for t in times[s]]
    assert steps and steps == list(range(steps[0], 4 * 100 + 1, every)), (s, times[s])
common = set.intersection(*(set(t) for t in times.values()))
assert len(common) >= frames // 2, f"the IGs wrote too few common instants: {times}"
worst, apart = 0.0, 1e9
same = pngdiff.same
for s in screens:
    for t in sorted(common):
        k = round(float(t) * 100) // every - 1  # the host's frame k is its step (k+1) * every
        ig = f"{d}/ig_{s}/frame_t{t}_{s}.png"
        r = pngdiff.diff(f"{d}/host/frame_{k:06d}_{s}.png", ig)
        print(s, t, r) if os.environ.get("IG_DEBUG") else None
        assert same(r), (s, t, r)
        worst = max(worst, r["mean_abs"])
    t = sorted(common)[-1]
    k = round(float(t) * 100) // every - 1 - 4  # 1 s earlier: the cab was 5 m back
    r = pngdiff.diff(f"{d}/host/frame_{k:06d}_{s}.png", f"{d}/ig_{s}/frame_t{t}_{s}.png")
    print("apart", s, r) if os.environ.get("IG_DEBUG") else None
    assert not same(r), ("a frame 1 s apart should differ", s, r)
    apart = min(apart, r["over_32"])
print(f"{len(common)} instants on {len(screens)} IGs; worst mean |difference| {worst:.3f} of 255 "
      f"(1 s apart: at least {100 * apart:.1f} % of pixels off by more than 32)")
PY
# The weather: the cab's exercise clears the night fog at 1.5 s (tests/data/ig/weather_change.toml);
# the IG, which starts from the scenario's night, draws what the cab's samples carry.
host_and_ig ig-weather front_left 3 "$here/../data/ig/weather_change.toml" w
python3 - "$dir" "$here/pngdiff.py" <<'PY' || exit 1
import os, sys
d = sys.argv[1]
sys.path.insert(0, os.path.dirname(sys.argv[2]))
import pngdiff
night = pngdiff.diff(f"{d}/hostw/frame_000001_front_left.png", f"{d}/hostw/frame_000005_front_left.png")
assert night["mean_abs"] > 50, ("night and noon should differ", night)
for k in (1, 3, 5):  # 1.0 s (night), 2.0 s and 3.0 s (noon)
    r = pngdiff.diff(f"{d}/hostw/frame_{k:06d}_front_left.png", f"{d}/igw/frame_t{(k + 1) * 0.5:010.4f}_front_left.png")
    assert pngdiff.same(r), ("weather", k, r)
print(f"weather: the IG's night and noon frames match the host's (night to noon: mean {night['mean_abs']:.0f})")
PY
# The scenario's objects: the obstacle exercise puts the barrier (red) into the world at 4.1 s;
# the IG, whose scenario has it out of the world, draws it where the cab's samples say.
host_and_ig ig-objects front_right 5.5 "$here/../../content/exercises/obstacle.toml" o
python3 - "$dir" "$here/pngdiff.py" <<'PY' || exit 1
import os, sys
d = sys.argv[1]
sys.path.insert(0, os.path.dirname(sys.argv[2]))
import pngdiff
red = {}
for k in (6, 9, 10):  # 3.5 s (no barrier yet), 5.0 s and 5.5 s (the barrier ahead)
    host, ig = f"{d}/hosto/frame_{k:06d}_front_right.png", f"{d}/igo/frame_t{(k + 1) * 0.5:010.4f}_front_right.png"
    r = pngdiff.diff(host, ig)
    assert pngdiff.same(r), ("objects", k, r)
    red[k] = pngdiff.red_fraction(ig)
assert red[6] == 0 and red[9] > 0.001 and red[10] > 0.001, ("the barrier on the IG's screen", red)
print(f"objects: the barrier appears on the IG as on the host ({100 * red[10]:.2f} % of the screen at 5.5 s)")
PY
# The other cabs: an IG of the follower f1 (slot 1) draws the lead 15 m ahead (its body red), as
# f1's own frames do. The IG dead-reckons the lead itself (to the wall time f1 sent the frame's
# sample), not as f1's peer table did, so the lead stands a little apart: a looser criterion.
timeout 120 "$cabsim" ig --classroom ig-peers --dds-domain $domain --cab f1 --screen front_right --frames "$dir/igp" \
  --frame-every 50 >"$dir/igp.out" 2>&1 &
sleep 3
timeout 120 "$cabsim" run --classroom ig-peers --dds-domain $domain --cab-id lead --classroom-cabs 2 --duration 4 \
  --display none >"$dir/lead.out" 2>&1 &
timeout 120 "$cabsim" run --classroom ig-peers --dds-domain $domain --cab-id f1 --classroom-slot 1 --classroom-cabs 2 \
  --duration 4 --display none --frames "$dir/hostp" --frame-every 50 >"$dir/hostp.out" 2>&1 || fail "f1: $(tail -3 "$dir/hostp.out")"
wait
python3 - "$dir" "$here/pngdiff.py" <<'PY' || exit 1
import os, sys
d = sys.argv[1]
sys.path.insert(0, os.path.dirname(sys.argv[2]))
import pngdiff
for k in (3, 7):  # 2.0 s and 4.0 s
    host, ig = f"{d}/hostp/frame_{k:06d}_front_right.png", f"{d}/igp/frame_t{(k + 1) * 0.5:010.4f}_front_right.png"
    r = pngdiff.diff(host, ig)
    assert r["mean_abs"] < 2.0 and r["over_32"] < 0.01, ("peers", k, r)
    lead_host, lead_ig = pngdiff.red_fraction(host), pngdiff.red_fraction(ig)
    assert lead_host > 0.005 and abs(lead_ig - lead_host) < 0.25 * lead_host, ("the lead on f1's screens", k, lead_host, lead_ig)
print(f"peers: the lead on the IG's screen: {100 * lead_ig:.2f} % of it, on f1's own {100 * lead_host:.2f} %")
PY
out=$("$cabsim" ig --classroom ig-test --dds-domain $domain --cab host --screen roof --wait 1 2>&1)
rc=$?
[ $rc -eq 2 ] || fail "an unknown screen: exit $rc, not 2"
echo "$out" | grep -q "cabsim: error: --screen 'roof' is not a screen of .*; allowed left, front_left, front_right, right" ||
  fail "unknown screen: $out"
out=$("$cabsim" ig --classroom ig-test --dds-domain $domain --cab nobody --screen left --wait 1 2>&1)
rc=$?
[ $rc -eq 2 ] || fail "an absent cab: exit $rc, not 2"
echo "$out" | grep -q "cabsim: error: no cab 'nobody' in classroom 'ig-test'" || fail "absent cab: $out"
echo "ok"
