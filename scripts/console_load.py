#!/usr/bin/env python3
"""The console under load, run by hand (a benchmark, not a test): issue 22's two findings.

  python3 scripts/console_load.py build/cabsim [--idle 1100] [--seconds 5] [--tls]

1. Idle connections: a real-time `cabsim run --console PORT` (its descriptor limit left at the
   default soft 1024) is sent IDLE connections that never say a word; over SECONDS it reports the
   CPU of the session's busiest thread (the console's I/O thread when it spins) and of the whole
   process, how many of the idle connections the server has closed, and whether a new client
   with the token is still answered, and how fast.
2. Review requests: one keep-alive client asks for the review of a recorded session as fast as it
   is answered for SECONDS: requests per second, the answers' statuses, and the process's CPU.
3. The running session's own recording (still being written) asked for 20 times a second over
   SECONDS: the CPU of the two busiest threads (the review worker, the console's).
Uses only Python's standard library; plain HTTP unless --tls (a certificate made by openssl).
"""
import argparse
import http.client
import json
import os
import resource
import socket
import ssl
import subprocess
import sys
import tempfile
import time

TOKEN = "load-test-token-0123456789"
CLK = os.sysconf("SC_CLK_TCK")


def thread_cpu_s(pid):
    """{thread id: CPU seconds} of a process."""
    out = {}
    for tid in os.listdir(f"/proc/{pid}/task"):
        try:
            with open(f"/proc/{pid}/task/{tid}/stat") as f:
                fields = f.read().rsplit(")", 1)[1].split()
            out[tid] = (int(fields[11]) + int(fields[12])) / CLK
        except OSError:
            pass
    return out


def cpu_over(pid, seconds):
    """(busiest thread's CPU %, the process's CPU %) over the next `seconds`."""
    before = thread_cpu_s(pid)
    time.sleep(seconds)
    after = thread_cpu_s(pid)
    deltas = [after[t] - before.get(t, 0.0) for t in after]
    return 100 * max(deltas) / seconds, 100 * sum(deltas) / seconds


def start_session(cabsim, work, extra):
    port_file = os.path.join(work, "out.txt")
    for attempt in range(10):
        port = 20000 + (os.getpid() * 7 + attempt * 977) % 30000
        out = open(port_file, "w")
        proc = subprocess.Popen([cabsim, "run", "--duration", "600", "--display", "none", "--no-sound",
                                 "--console", str(port), "--console-token", TOKEN] + extra,
                                stdout=out, stderr=subprocess.STDOUT, cwd=work,
                                preexec_fn=lambda: resource.setrlimit(resource.RLIMIT_NOFILE, (1024, 1024)))
        for _ in range(200):
            time.sleep(0.05)
            text = open(port_file).read()
            if "console at" in text:
                return proc, port
            if proc.poll() is not None:
                break
        proc.kill()
        proc.wait()
        if "cannot listen" not in open(port_file).read():
            sys.exit("cabsim did not start: " + open(port_file).read())
    sys.exit("no free port")


def connection(port, tls_ctx, timeout=5.0, source="127.0.0.1"):
    if tls_ctx:
        return http.client.HTTPSConnection("127.0.0.1", port, timeout=timeout, context=tls_ctx, source_address=(source, 0))
    return http.client.HTTPConnection("127.0.0.1", port, timeout=timeout, source_address=(source, 0))


def timed_get(port, tls_ctx, path, timeout=5.0, source="127.0.0.1"):
    """(status or an error's name, seconds) of one GET with the token on a new connection."""
    t0 = time.monotonic()
    try:
        c = connection(port, tls_ctx, timeout, source)
        c.request("GET", path, headers={"Authorization": "Bearer " + TOKEN})
        status = c.getresponse().status
        c.close()
    except (OSError, http.client.HTTPException) as e:
        status = type(e).__name__
    return status, time.monotonic() - t0


def idle_flood(cabsim, work, args, extra, tls_ctx):
    proc, port = start_session(cabsim, work, extra)
    try:
        time.sleep(1.0)
        quiet_thread, quiet_total = cpu_over(proc.pid, args.seconds)
        idle = []
        for _ in range(args.idle):
            s = socket.socket()
            s.setblocking(False)
            s.connect_ex(("127.0.0.1", port))
            idle.append(s)
        time.sleep(0.5)
        thread, total = cpu_over(proc.pid, args.seconds)
        # The instructor at another address (127.0.0.2: another machine of the network), and at
        # the flood's own address.
        other = timed_get(port, tls_ctx, "/api/signals", source="127.0.0.2")
        same = timed_get(port, tls_ctx, "/api/signals")
        closed = 0
        for s in idle:
            try:
                closed += s.recv(1) == b""
            except BlockingIOError:
                pass
            except OSError:
                closed += 1
        for s in idle:
            s.close()
        return {"idle_connections": args.idle, "seconds": args.seconds,
                "before_flood": {"busiest_thread_cpu_pct": round(quiet_thread, 1), "process_cpu_pct": round(quiet_total, 1)},
                "during_flood": {"busiest_thread_cpu_pct": round(thread, 1), "process_cpu_pct": round(total, 1)},
                "idle_closed_by_server": closed,
                "new_client_other_address": {"status": other[0], "seconds": round(other[1], 3)},
                "new_client_same_address": {"status": same[0], "seconds": round(same[1], 3)}}
    finally:
        proc.kill()
        proc.wait()


def review_rate(cabsim, work, args, extra, tls_ctx):
    rec_dir = os.path.join(work, "recordings")
    os.makedirs(rec_dir, exist_ok=True)
    subprocess.run([cabsim, "run", "--fast", "--duration", "60", "--display", "none", "--no-sound",
                    "--record", os.path.join(rec_dir, "r.cbrec")], cwd=work, check=True, stdout=subprocess.DEVNULL)
    proc, port = start_session(cabsim, work, extra + ["--console-recordings", rec_dir])
    try:
        c = connection(port, tls_ctx)
        path = "/api/recordings/r.cbrec/review"
        statuses = {}

        def ask():
            c.request("GET", path, headers={"Authorization": "Bearer " + TOKEN})
            r = c.getresponse()
            body = r.read()
            statuses[r.status] = statuses.get(r.status, 0) + 1
            return r.status, body

        t0 = time.monotonic()
        while ask()[0] == 202 and time.monotonic() - t0 < 60:
            time.sleep(0.05)
        first_s = time.monotonic() - t0
        statuses.clear()
        before = thread_cpu_s(proc.pid)
        n, t0 = 0, time.monotonic()
        size = 0
        while time.monotonic() - t0 < args.seconds:
            size = len(ask()[1])
            n += 1
        wall = time.monotonic() - t0
        after = thread_cpu_s(proc.pid)
        deltas = [after[t] - before.get(t, 0.0) for t in after]
        return {"first_review_s": round(first_s, 2), "requests": n, "requests_per_s": round(n / wall, 1),
                "answer_bytes": size, "statuses": statuses,
                "busiest_thread_cpu_pct": round(100 * max(deltas) / wall, 1),
                "process_cpu_pct": round(100 * sum(deltas) / wall, 1)}
    finally:
        proc.kill()
        proc.wait()


def review_growing(cabsim, work, args, extra, tls_ctx):
    """The running session's own recording, reviewed again and again while it is written."""
    rec_dir = os.path.join(work, "live")
    os.makedirs(rec_dir, exist_ok=True)
    proc, port = start_session(cabsim, work, extra + ["--record", os.path.join(rec_dir, "live.cbrec"),
                                                      "--console-recordings", rec_dir])
    try:
        time.sleep(3.0)
        c = connection(port, tls_ctx)
        statuses = {}
        before = thread_cpu_s(proc.pid)
        n, t0 = 0, time.monotonic()
        while time.monotonic() - t0 < args.seconds:
            c.request("GET", "/api/recordings/live.cbrec/review", headers={"Authorization": "Bearer " + TOKEN})
            r = c.getresponse()
            r.read()
            statuses[r.status] = statuses.get(r.status, 0) + 1
            n += 1
            time.sleep(0.05)  # 20 a second: a page polling hard
        wall = time.monotonic() - t0
        after = thread_cpu_s(proc.pid)
        deltas = sorted((after[t] - before.get(t, 0.0) for t in after), reverse=True)
        return {"requests": n, "statuses": statuses, "busiest_thread_cpu_pct": round(100 * deltas[0] / wall, 1),
                "second_thread_cpu_pct": round(100 * deltas[1] / wall, 1),
                "process_cpu_pct": round(100 * sum(deltas) / wall, 1)}
    finally:
        proc.kill()
        proc.wait()


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("cabsim")
    p.add_argument("--idle", type=int, default=1100)
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--tls", action="store_true")
    args = p.parse_args()
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    resource.setrlimit(resource.RLIMIT_NOFILE, (max(soft, min(hard, args.idle + 256)), hard))
    cabsim = os.path.abspath(args.cabsim)
    with tempfile.TemporaryDirectory() as work:
        extra, tls_ctx = [], None
        if args.tls:
            subprocess.run(["openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-subj", "/CN=localhost", "-days", "1",
                            "-keyout", f"{work}/key.pem", "-out", f"{work}/cert.pem"], check=True, stderr=subprocess.DEVNULL)
            extra = ["--console-tls-cert", f"{work}/cert.pem", "--console-tls-key", f"{work}/key.pem"]
            tls_ctx = ssl.create_default_context(cafile=f"{work}/cert.pem")
            tls_ctx.check_hostname = False
        result = {"cabsim": args.cabsim, "tls": args.tls,
                  "idle_flood": idle_flood(cabsim, work, args, extra, tls_ctx),
                  "review": review_rate(cabsim, work, args, extra, tls_ctx),
                  "review_growing": review_growing(cabsim, work, args, extra, tls_ctx)}
    print(json.dumps(result, indent=1))


if __name__ == "__main__":
    main()
