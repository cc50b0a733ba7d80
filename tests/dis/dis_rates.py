#!/usr/bin/env python3
"""PDUs per second per entity on the road loop (content/scenarios/default.toml, the light
utility vehicle's laps): the same --fast session with the standard's thresholds (1 m, 3 deg,
5 s heartbeat), with the heartbeat only (thresholds out of reach), and with every step's
deviation sent (thresholds 0). Prints one line per setting; the counts are the summaries'
dis.pdus_sent (simulation time, so the figures do not depend on the machine).

    python3 tests/dis/dis_rates.py build/cabsim [--duration 300]
"""
import argparse, json, os, random, subprocess, sys, tempfile

ap = argparse.ArgumentParser()
ap.add_argument("cabsim")
ap.add_argument("--duration", type=float, default=300.0)
a = ap.parse_args()
settings = [
    ("thresholds 1 m / 3 deg, heartbeat 5 s", []),
    ("heartbeat only (5 s)", ["--dis-position-threshold", "1000", "--dis-orientation-threshold", "180"]),
    ("every step (thresholds 0)", ["--dis-position-threshold", "0", "--dis-orientation-threshold", "0"]),
]
with tempfile.TemporaryDirectory() as d:
    for name, extra in settings:
        port = random.randint(20000, 40000)  # the cab's own socket takes its PDUs back and ignores them
        out = os.path.join(d, "s.json")
        subprocess.run([a.cabsim, "run", "--fast", "--display", "none", "--duration", str(a.duration), "--dis",
                        f"udp:127.0.0.1:{port}", "--summary", out, "--log", os.path.join(d, "l.csv"),
                        "--record", os.path.join(d, "r.cbrec")] + extra, check=True, stdout=subprocess.DEVNULL,
                       stderr=subprocess.DEVNULL)
        sent = json.load(open(out))["dis"]["pdus_sent"]
        print(f"{name:40s} {sent:7d} PDUs in {a.duration:.0f} s: {sent / a.duration:7.2f} PDU/s per entity")
