#!/usr/bin/env python3
"""The classroom's figures (issue 16): N headless real-time cabs on this machine, each seeing all
the others, for N in 2, 4, 8, 16 (or those given), in one run. For each N it prints, over the N
cabs, the worst and median of each cab's tick lateness (its summary's `pacing`), the state's age
at the receiver (publish to applied; each cab's `classroom.state_age_*`), the samples received
against those sent, and the CPU each cab used, less that of one cab alone (no classroom) for the
same time: the classroom's cost per cab (DDS, dead reckoning, the peers' bodies).

  python3 tests/bench/classroom_bench.py [build/cabsim] [--duration S] [--cabs 2,4,8,16] [--veth] [--json OUT]

--veth (as root, with iproute2) also runs two cabs in two network namespaces joined by a veth
pair, so that the samples cross a network interface (multicast discovery), not the loopback.

A benchmark, not a test: it prints figures (the goal: 16 cabs in real time, state age p99 at
most one external step + 5 ms, no session's tick p99 lateness over 1 ms). The cabs talk over the
loopback interface with Cyclone's participant index raised (more than about nine participants on
one machine need it); each N runs in its own DDS domain.
"""
import argparse
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

URI = ("<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/></Interfaces></General>"
       "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>60</MaxAutoParticipantIndex>"
       "<Peers><Peer address=\"127.0.0.1\"/></Peers></Discovery></Domain></CycloneDDS>")


def run_cabs(cabsim, n, duration, domain, work, classroom=True):
    """Starts n cabs at once; returns [(summary, cpu_s)] in cab order."""
    procs = []
    env = dict(os.environ, CYCLONEDDS_URI=URI)
    for k in range(n):
        summary = os.path.join(work, f"cab{k}.json")
        args = [cabsim, "run", "--display", "none", "--duration", str(duration), "--summary", summary]
        if classroom:
            args += ["--classroom", f"bench{n}", "--dds-domain", str(domain), "--cab-id", f"cab{k}",
                     "--classroom-slot", str(k % 64), "--classroom-cabs", str(n), "--classroom-wait", "120"]
        procs.append((subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=open(os.path.join(work, f"cab{k}.err"), "w"),
                                       env=env), summary))
    out = []
    for p, summary in procs:
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        if p.returncode != 0:
            sys.exit(f"a cab failed ({p.returncode}): {open(summary.replace('.json', '.err')).read()[-500:]}")
        out.append((json.load(open(summary)), usage.ru_utime + usage.ru_stime))
    return out


def run_veth(cabsim, duration, work):
    """Two cabs, each in its own network namespace, joined by a veth pair; returns their summaries."""
    sh = lambda *c: subprocess.run(c, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    subprocess.run(["ip", "netns", "del", "cabsim_a"], stderr=subprocess.DEVNULL)
    subprocess.run(["ip", "netns", "del", "cabsim_b"], stderr=subprocess.DEVNULL)
    try:
        sh("ip", "netns", "add", "cabsim_a")
        sh("ip", "netns", "add", "cabsim_b")
        sh("ip", "link", "add", "cabsim_va", "type", "veth", "peer", "name", "cabsim_vb")
        for ns, dev, addr in (("cabsim_a", "cabsim_va", "10.77.0.1/24"), ("cabsim_b", "cabsim_vb", "10.77.0.2/24")):
            sh("ip", "link", "set", dev, "netns", ns)
            sh("ip", "netns", "exec", ns, "ip", "addr", "add", addr, "dev", dev)
            sh("ip", "netns", "exec", ns, "ip", "link", "set", dev, "up")
            sh("ip", "netns", "exec", ns, "ip", "link", "set", "lo", "up")
        procs = []
        for k, (ns, dev) in enumerate((("cabsim_a", "cabsim_va"), ("cabsim_b", "cabsim_vb"))):
            uri = f"<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"{dev}\"/></Interfaces></General></Domain></CycloneDDS>"
            summary = os.path.join(work, f"veth{k}.json")
            procs.append((subprocess.Popen(["ip", "netns", "exec", ns, "env", f"CYCLONEDDS_URI={uri}", cabsim, "run", "--display", "none",
                                            "--duration", str(duration), "--summary", summary, "--classroom", "veth",
                                            "--cab-id", f"cab{k}", "--classroom-slot", str(k), "--classroom-cabs", "2"],
                                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL), summary))
        for p, _ in procs:
            p.wait()
        return [json.load(open(summary)) for _, summary in procs]
    finally:
        subprocess.run(["ip", "netns", "del", "cabsim_a"], stderr=subprocess.DEVNULL)
        subprocess.run(["ip", "netns", "del", "cabsim_b"], stderr=subprocess.DEVNULL)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cabsim", nargs="?", default="build/cabsim")
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--cabs", default="2,4,8,16")
    ap.add_argument("--veth", action="store_true")
    ap.add_argument("--json")
    a = ap.parse_args()
    work = tempfile.mkdtemp(prefix="classroom-bench-")
    try:
        alone = run_cabs(a.cabsim, 1, a.duration, 0, work, classroom=False)[0]
        alone_cpu = alone[1]
        rows = []
        for i, n in enumerate(int(x) for x in a.cabs.split(",")):
            t0 = time.monotonic()
            cabs = run_cabs(a.cabsim, n, a.duration, 60 + i, work)
            steps = a.duration / 0.01
            lateness_p99 = [s["pacing"]["lateness_p99_ms"] for s, _ in cabs]
            age_median = [s["classroom"]["state_age_median_ms"] for s, _ in cabs]
            age_p99 = [s["classroom"]["state_age_p99_ms"] for s, _ in cabs]
            received = [s["classroom"]["samples_received"] / ((n - 1) * steps) for s, _ in cabs]
            extra_cpu = [(cpu - alone_cpu) / a.duration for _, cpu in cabs]
            rows.append({
                "cabs": n,
                "tick_lateness_p99_ms": {"median": statistics.median(lateness_p99), "max": max(lateness_p99)},
                "late_over_1ms_max": max(s["pacing"]["late_over_1ms"] for s, _ in cabs),
                "state_age_median_ms": {"median": statistics.median(age_median), "max": max(age_median)},
                "state_age_p99_ms": {"median": statistics.median(age_p99), "max": max(age_p99)},
                "samples_received_share": {"min": min(received), "median": statistics.median(received)},
                "classroom_cpu_per_cab": {"median": statistics.median(extra_cpu), "max": max(extra_cpu)},
                "cpu_per_cab": statistics.median(cpu for _, cpu in cabs) / a.duration,
                "wall_s": time.monotonic() - t0,
            })
        alone_row = {"cpu_per_cab": alone_cpu / a.duration, "tick_lateness_p99_ms": alone[0]["pacing"]["lateness_p99_ms"]}
        print(f"one cab alone (no classroom): {alone_row['cpu_per_cab'] * 100:.1f} % of a core, "
              f"tick lateness p99 {alone_row['tick_lateness_p99_ms']:.3f} ms ({a.duration:g} s real time each)")
        print(f"{'cabs':>4}  {'tick p99 ms (med/max)':>22}  {'>1ms max':>8}  {'age med ms':>10}  {'age p99 ms (med/max)':>21}"
              f"  {'received':>8}  {'classroom CPU/cab':>17}")
        for r in rows:
            print(f"{r['cabs']:>4}  {r['tick_lateness_p99_ms']['median']:>10.3f} / {r['tick_lateness_p99_ms']['max']:<9.3f}"
                  f"  {r['late_over_1ms_max']:>8}  {r['state_age_median_ms']['median']:>10.2f}"
                  f"  {r['state_age_p99_ms']['median']:>9.2f} / {r['state_age_p99_ms']['max']:<9.2f}"
                  f"  {r['samples_received_share']['min'] * 100:>7.1f}%  {r['classroom_cpu_per_cab']['median'] * 100:>15.1f} %")
        veth = []
        if a.veth:
            for k, s in enumerate(run_veth(a.cabsim, a.duration, work)):
                c = s["classroom"]
                veth.append({"cab": k, "tick_lateness_p99_ms": s["pacing"]["lateness_p99_ms"],
                             "state_age_median_ms": c["state_age_median_ms"], "state_age_p99_ms": c["state_age_p99_ms"],
                             "samples_received_share": c["samples_received"] / (a.duration / 0.01)})
                print(f"veth, cab {k}: tick p99 {veth[-1]['tick_lateness_p99_ms']:.3f} ms, state age median "
                      f"{c['state_age_median_ms']:.2f} ms, p99 {c['state_age_p99_ms']:.2f} ms, received "
                      f"{veth[-1]['samples_received_share'] * 100:.1f}%")
        if a.json:
            json.dump({"alone": alone_row, "classroom": rows, "veth": veth, "duration_s": a.duration}, open(a.json, "w"), indent=2)
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    main()
