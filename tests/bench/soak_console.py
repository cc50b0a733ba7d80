#!/usr/bin/env python3
"""Console clients for the soak (tests/bench/soak.sh): WebSocket clients of the instructor
console, Python standard library only (RFC 6455 by hand: handshake, masked client frames).

Reading clients read every message, answer pings, count telemetry and send a harmless command
(a fog distance) every 5 s; the first also sends a burst of 60 commands every 60 s, over the
console's rate limit (50 a second), whose refusals are counted. Silent clients send a command
every 10 s but never read a byte: the server must not stall for them (it skips their telemetry,
then lets them go). Runs until the server closes the connections (the session ended) or
--seconds pass, then prints one JSON object.

usage: soak_console.py PORT TOKEN_FILE --reading N --silent M --seconds S
"""
import argparse
import base64
import json
import os
import select
import socket
import struct
import threading
import time


def handshake(port, token):
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall((f"GET /ws?token={token} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nUpgrade: websocket\r\n"
               f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n\r\n").encode())
    head = b""
    while b"\r\n\r\n" not in head:
        chunk = s.recv(1)  # byte by byte: nothing after the head may be swallowed here
        if not chunk:
            raise ConnectionError("closed during the handshake")
        head += chunk
    status = head.split(b"\r\n", 1)[0]
    if b" 101 " not in status:
        raise ConnectionError("handshake refused: " + status.decode(errors="replace"))
    s.settimeout(None)
    return s


def frame(opcode, payload):
    mask = os.urandom(4)
    n = len(payload)
    head = bytes([0x80 | opcode])
    if n < 126:
        head += bytes([0x80 | n])
    elif n < 65536:
        head += bytes([0x80 | 126]) + struct.pack(">H", n)
    else:
        head += bytes([0x80 | 127]) + struct.pack(">Q", n)
    return head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload))


def command(n):
    # Fog between 4000 and 5000 m: recorded as a set request, so the replay applies it too.
    return json.dumps({"cmd": "set", "signal": "weather/visibility_m", "value": 4000 + (n % 11) * 100,
                       "id": n}).encode()


class Reader:
    def __init__(self, sock):
        self.sock, self.buf = sock, b""

    def _need(self, n):
        while len(self.buf) < n:
            chunk = self.sock.recv(65536)
            if not chunk:
                raise EOFError
            self.buf += chunk

    def message(self):
        """The next whole message (opcode, payload), its fragments joined; control frames as they come."""
        opcode, parts = None, []
        while True:
            fin, op, payload = self._frame()
            if op >= 8:  # close, ping, pong: never fragmented, may come between fragments
                return op, payload
            opcode = op if opcode is None else opcode
            parts.append(payload)
            if fin:
                return opcode, b"".join(parts)

    def _frame(self):
        self._need(2)
        b0, b1 = self.buf[0], self.buf[1]
        n, at = b1 & 0x7F, 2
        if n == 126:
            self._need(4)
            n, at = struct.unpack(">H", self.buf[2:4])[0], 4
        elif n == 127:
            self._need(10)
            n, at = struct.unpack(">Q", self.buf[2:10])[0], 10
        self._need(at + n)
        payload, self.buf = self.buf[at:at + n], self.buf[at + n:]
        return bool(b0 & 0x80), b0 & 0x0F, payload


def reading_client(port, token, index, stop_at, out):
    st = out[index] = {"kind": "reading", "telemetry": 0, "acks": 0, "rate_refused": 0, "other_errors": 0,
                       "sent": 0, "seconds": 0.0, "error": None}
    start = time.monotonic()
    try:
        s = handshake(port, token)
        lock = threading.Lock()

        def send(opcode, payload):
            with lock:
                s.sendall(frame(opcode, payload))

        def sender():
            n, next_burst = 0, start + 30
            while time.monotonic() < stop_at:
                time.sleep(5)
                try:
                    send(1, command(index * 1000000 + n))
                    n += 1
                    st["sent"] += 1
                    if index == 0 and time.monotonic() >= next_burst:
                        for _ in range(60):
                            send(1, command(index * 1000000 + n))
                            n += 1
                            st["sent"] += 1
                        next_burst += 60
                except OSError:
                    return

        threading.Thread(target=sender, daemon=True).start()
        r = Reader(s)
        while time.monotonic() < stop_at:
            opcode, payload = r.message()
            if opcode == 9:
                send(10, payload)
            elif opcode == 8:
                break
            elif opcode == 1:
                m = json.loads(payload)
                t = m.get("type")
                if t == "telemetry":
                    st["telemetry"] += 1
                elif t == "ack":
                    st["acks"] += 1
                elif t == "error":
                    st["rate_refused" if "too many commands" in m.get("error", "") else "other_errors"] += 1
    except EOFError:
        pass
    except OSError as e:
        st["error"] = str(e)
    st["seconds"] = time.monotonic() - start


def silent_client(port, token, index, stop_at, out):
    st = out[index] = {"kind": "silent", "sent": 0, "seconds": 0.0, "closed_by_server_after_s": None, "error": None}
    start = time.monotonic()
    try:
        s = handshake(port, token)
        poller = select.poll()
        poller.register(s, select.POLLRDHUP | select.POLLHUP | select.POLLERR)
        next_send = start + 10
        while time.monotonic() < stop_at:
            if poller.poll(1000):  # the server hung up (its data is never read)
                st["closed_by_server_after_s"] = round(time.monotonic() - start, 1)
                break
            if time.monotonic() >= next_send:
                s.sendall(frame(1, command(index * 1000000 + st["sent"])))
                st["sent"] += 1
                next_send += 10
    except OSError as e:
        st["error"] = str(e)
        st["closed_by_server_after_s"] = round(time.monotonic() - start, 1)
    st["seconds"] = time.monotonic() - start


def main():
    a = argparse.ArgumentParser()
    a.add_argument("port", type=int)
    a.add_argument("token_file")
    a.add_argument("--reading", type=int, default=12)
    a.add_argument("--silent", type=int, default=4)
    a.add_argument("--seconds", type=float, default=3600)
    args = a.parse_args()
    token = open(args.token_file).readline().strip()
    stop_at = time.monotonic() + args.seconds
    out = [None] * (args.reading + args.silent)
    threads = [threading.Thread(target=reading_client if i < args.reading else silent_client,
                                args=(args.port, token, i, stop_at, out), daemon=True)
               for i in range(args.reading + args.silent)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(args.seconds + 30)
    reading = [c for c in out if c and c["kind"] == "reading"]
    silent = [c for c in out if c and c["kind"] == "silent"]
    rates = sorted(c["telemetry"] / c["seconds"] for c in reading if c["seconds"] > 0)
    print(json.dumps({
        "reading_clients": len(reading), "silent_clients": len(silent),
        "telemetry_hz_min": round(rates[0], 2) if rates else None,
        "telemetry_hz_median": round(rates[len(rates) // 2], 2) if rates else None,
        "commands_sent": sum(c["sent"] for c in reading),
        "commands_acked": sum(c["acks"] for c in reading),
        "commands_rate_refused": sum(c["rate_refused"] for c in reading),
        "commands_other_errors": sum(c["other_errors"] for c in reading),
        "client_errors": [c["error"] for c in out if c and c["error"]],
        "silent_commands_sent": sum(c["sent"] for c in silent),
        "silent_closed_by_server_after_s": [c["closed_by_server_after_s"] for c in silent],
    }))


if __name__ == "__main__":
    main()
