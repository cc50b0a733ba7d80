#!/usr/bin/env python3
"""Benchmark of the image generators (prints figures; not a test): a host cab in real time on
loopback DDS and N IGs (`cabsim ig --display offscreen`, one screen each, --frame-log) for D
seconds. Prints, median and p99:
  age_ms   the age of what an IG draws: its frame's wall clock less the send clock of the newest
           host sample the frame was drawn from (host step published -> IG frame done);
  skew_ms  the skew between IGs: at each frame of the first IG, the simulation time each other IG
           was showing then (its latest frame done by that wall clock), the largest difference
           among them (ms of simulation time; real time, so ms of the wall too).
Usage: tests/ig/ig_bench.py build/cabsim [--igs 4] [--duration 20] [--display-fps 60]"""
import argparse, bisect, csv, json, os, statistics, subprocess, tempfile, time

SCREENS = ["left", "front_left", "front_right", "right"]


def pct(v, q):
    v = sorted(v)
    return v[int(q * (len(v) - 1))] if v else float("nan")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cabsim")
    ap.add_argument("--igs", type=int, default=4)
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--display-fps", type=float, default=60.0)
    a = ap.parse_args()
    env = dict(os.environ, CYCLONEDDS_URI='<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/>'
               '</Interfaces></General></Domain></CycloneDDS>')
    domain = 220 + os.getpid() % 13
    d = tempfile.mkdtemp()
    igs = []
    for k in range(a.igs):
        igs.append(subprocess.Popen([a.cabsim, "ig", "--classroom", "ig-bench", "--dds-domain", str(domain), "--cab", "host",
                                     "--screen", SCREENS[k % 4], "--display", "offscreen", "--display-fps", str(a.display_fps),
                                     "--frame-log", f"{d}/ig{k}.csv"], env=env, stdout=subprocess.DEVNULL,
                                    stderr=open(f"{d}/ig{k}.err", "w")))
    time.sleep(3)
    subprocess.run([a.cabsim, "run", "--classroom", "ig-bench", "--dds-domain", str(domain), "--cab-id", "host",
                    "--duration", str(a.duration), "--display", "none", "--summary", f"{d}/host.json"],
                   env=env, stdout=subprocess.DEVNULL, check=True)
    for p in igs:
        p.wait(timeout=60)
    logs = []
    for k in range(a.igs):
        rows = list(csv.DictReader(open(f"{d}/ig{k}.csv")))
        logs.append([(int(r["frame_unix_ns"]), float(r["time_s"]), int(r["sample_sent_unix_ns"])) for r in rows])
    ages = [(w - sent) * 1e-6 for log in logs for (w, _, sent) in log[len(log) // 10:]]  # the first tenth: start-up
    skews = []
    walls = [[w for (w, _, _) in log] for log in logs]
    for (w, t0, _) in logs[0][len(logs[0]) // 10:]:
        shown = [t0]
        for log, wl in zip(logs[1:], walls[1:]):
            i = bisect.bisect_right(wl, w) - 1
            if i < 0 or i + 1 >= len(log):
                break
            shown.append(log[i][1])  # what it was showing then: its latest frame done
        else:
            skews.append((max(shown) - min(shown)) * 1e3)
    frames = [len(log) for log in logs]
    print(json.dumps({"igs": a.igs, "duration_s": a.duration, "display_fps": a.display_fps, "frames": frames,
                      "age_ms": {"median": round(statistics.median(ages), 2), "p99": round(pct(ages, 0.99), 2)},
                      "skew_ms": {"median": round(statistics.median(skews), 2), "p99": round(pct(skews, 0.99), 2)}}))


if __name__ == "__main__":
    main()
