#!/usr/bin/env python3
"""Another DIS simulator beside a cabsim cab on loopback, for tests/dis/dis_cli.sh.

Listens on 127.0.0.1:PORT (more specific than the cab's 0.0.0.0:PORT, so the cab's PDUs come
here), writes every datagram it receives into a pcap file (the classic format written here: a
24-byte header, then a 16-byte header per record; LINKTYPE_RAW with an IPv4 and a UDP header made
for each datagram, so Wireshark sees the ports), and once the cab's first PDU arrives sends its
own entity's PDUs and a set of bad datagrams to 127.0.0.2:PORT, which only the cab's socket takes.
The PDUs are built from IEEE 1278.1-2012's layout by this script, not by cabsim's code.
"""
import argparse, json, math, socket, struct, sys, time

A = 6378137.0
F = 1 / 298.257223563
E2 = F * (2 - F)


def ecef(lat_deg, lon_deg, h):
    lat, lon = math.radians(lat_deg), math.radians(lon_deg)
    n = A / math.sqrt(1 - E2 * math.sin(lat) ** 2)
    return ((n + h) * math.cos(lat) * math.cos(lon), (n + h) * math.cos(lat) * math.sin(lon), (n * (1 - E2) + h) * math.sin(lat))


def entity_state(exercise, site, app, entity, location, velocity, version=7, pdu_type=1, length=144, records=0):
    b = struct.pack(">BBBBIHBB", version, exercise, pdu_type, 1, 0, length, 0, 0)
    b += struct.pack(">HHHBB", site, app, entity, 2, records)  # force 2: opposing
    b += struct.pack(">BBHBBBB", 1, 1, 225, 7, 12, 0, 0)          # an FMTV truck
    b += struct.pack(">BBHBBBB", 0, 0, 0, 0, 0, 0, 0)
    b += struct.pack(">fff", *velocity) + struct.pack(">ddd", *location) + struct.pack(">fff", 0.0, 0.0, 0.0)
    b += struct.pack(">I", 0) + struct.pack(">B", 2) + bytes(15)    # DRM 2: FPW
    b += struct.pack(">ffffff", 0, 0, 0, 0, 0, 0)
    b += struct.pack(">B", 1) + b"OPFOR 1".ljust(11, b"\0") + struct.pack(">I", 0)
    assert len(b) == 144
    return b


def ip_udp(payload, src_port, dst_port):
    """An IPv4 + UDP header for a loopback datagram (UDP checksum 0: none, allowed on IPv4)."""
    total = 20 + 8 + len(payload)
    h = struct.pack(">BBHHHBBH4s4s", 0x45, 0, total, 0, 0x4000, 64, 17, 0, socket.inet_aton("127.0.0.1"), socket.inet_aton("127.0.0.1"))
    s = sum(struct.unpack(">10H", h))
    s = (s & 0xFFFF) + (s >> 16)
    s = (s & 0xFFFF) + (s >> 16)
    h = h[:10] + struct.pack(">H", ~s & 0xFFFF) + h[12:]
    return h + struct.pack(">HHHH", src_port, dst_port, 8 + len(payload), 0) + payload


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--port", type=int, required=True)
    ap.add_argument("--pcap", required=True)
    ap.add_argument("--seconds", type=float, required=True, help="how long to listen after the first PDU")
    ap.add_argument("--exercise", type=int, required=True)
    ap.add_argument("--report", required=True, help="JSON: what was sent")
    ap.add_argument("--obstacle-ahead", type=float, default=None,
                    help="instead: a standing truck (DRM 1) this far east of the cab's first position, every 0.5 s")
    a = ap.parse_args()

    rx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    rx.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    rx.bind(("127.0.0.1", a.port))
    rx.settimeout(30.0)
    pcap = open(a.pcap, "wb")
    pcap.write(struct.pack("<IHHiIII", 0xA1B2C3D4, 2, 4, 0, 0, 65535, 101))  # LINKTYPE_RAW

    def record(data, src_port):
        t = time.time()
        frame = ip_udp(data, src_port, a.port)
        pcap.write(struct.pack("<IIII", int(t), int((t % 1) * 1e6), len(frame), len(frame)) + frame)

    data, src = rx.recvfrom(65536)  # the cab is up
    record(data, src[1])
    rx.settimeout(0.02)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    cab = ("127.0.0.2", a.port)
    if a.obstacle_ahead is not None:
        obstacle(a, data, rx, tx, cab, record)
        return
    # The other entity: 5:6:7 of the same exercise, 30 m east and 40 m north of the map origin
    # (the default geo-reference 0 N 0 E 0 m: east is ECEF +y, north +z, up +x), going east at 5 m/s.
    x0 = (A + 1.0, 30.0, 40.0)
    good = 0
    bad = {"truncated": 0, "length_mismatch": 0, "wrong_version": 0, "not_entity_state": 0, "implausible": 0}
    start = time.time()
    next_send = start
    k = 0
    while time.time() - start < a.seconds:
        try:
            data, src = rx.recvfrom(65536)
            record(data, src[1])
        except socket.timeout:
            pass
        if time.time() >= next_send and time.time() - start < a.seconds - 1.5:
            loc = (x0[0], x0[1] + 5.0 * 0.2 * k, x0[2])
            tx.sendto(entity_state(a.exercise, 5, 6, 7, loc, (0.0, 5.0, 0.0)), cab)
            good += 1
            k += 1
            next_send += 0.2
    # The bad ones, once each, after the good ones.
    pdu = entity_state(a.exercise, 8, 8, 8, x0, (0.0, 0.0, 0.0))
    tx.sendto(pdu[:60], cab); bad["truncated"] += 1
    tx.sendto(pdu[:143], cab); bad["truncated"] += 1
    tx.sendto(entity_state(a.exercise, 8, 8, 8, x0, (0, 0, 0), length=140), cab); bad["length_mismatch"] += 1
    tx.sendto(pdu + b"\0\0", cab); bad["length_mismatch"] += 1
    tx.sendto(entity_state(a.exercise, 8, 8, 8, x0, (0, 0, 0), version=6), cab); bad["wrong_version"] += 1
    tx.sendto(entity_state(a.exercise, 8, 8, 8, x0, (0, 0, 0), pdu_type=2), cab); bad["not_entity_state"] += 1
    tx.sendto(entity_state(a.exercise, 8, 8, 8, (float("nan"), 0.0, 0.0), (0, 0, 0)), cab); bad["implausible"] += 1
    tx.sendto(entity_state(a.exercise, 8, 8, 8, (0.0, 0.0, 0.0), (0, 0, 0)), cab); bad["implausible"] += 1
    tx.sendto(entity_state(a.exercise, 8, 8, 8, (1e13, 0.0, 0.0), (0, 0, 0)), cab); bad["implausible"] += 1
    tx.sendto(entity_state(a.exercise, 8, 8, 8, x0, (1e9, 0.0, 0.0)), cab); bad["implausible"] += 1
    other_exercise = entity_state((a.exercise % 255) + 1, 9, 9, 9, x0, (0.0, 0.0, 0.0))
    tx.sendto(other_exercise, cab)
    end = time.time() + 1.0
    while time.time() < end:
        try:
            data, src = rx.recvfrom(65536)
            record(data, src[1])
        except socket.timeout:
            pass
    pcap.close()
    json.dump({"good": good, "bad": bad, "other_exercise": 1}, open(a.report, "w"))


def obstacle(a, first, rx, tx, cab, record):
    """A truck standing on the cab's road: at the default geo-reference (0 N 0 E 0 m) the map's
    east, north, up are ECEF y, z and x - 6378137 m."""
    ex, ey, ez = struct.unpack(">ddd", first[48:72])
    east, north, up = ey, ez, ex - A
    where = (A + up, east + a.obstacle_ahead, north)
    pdu = bytearray(entity_state(a.exercise, 5, 6, 8, where, (0.0, 0.0, 0.0)))
    pdu[88] = 1  # DRM 1: static
    start = next_send = time.time()
    sent = 0
    while time.time() - start < a.seconds:
        if time.time() >= next_send:
            tx.sendto(bytes(pdu), cab)
            sent += 1
            next_send += 0.5
        try:
            data, src = rx.recvfrom(65536)
            record(data, src[1])
        except socket.timeout:
            pass
    json.dump({"good": sent, "x": east + a.obstacle_ahead, "y": north, "z": up}, open(a.report, "w"))


if __name__ == "__main__":
    main()
