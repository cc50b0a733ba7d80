#!/usr/bin/env python3
"""Pixel difference of two 8-bit RGB PNGs of one size (the render's write_png output), with only
Python's zlib: prints {"mean_abs": mean |a-b| over every channel value (0..255), "over_32":
fraction of pixels whose largest channel difference exceeds 32}."""
import json
import struct
import sys
import zlib


def read_png(path):
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour == 2, f"{path}: not 8-bit RGB"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    raw, stride = zlib.decompress(idat), width * 3
    out, prev = bytearray(), bytearray(stride)
    for row in range(height):
        f, line = raw[row * (stride + 1)], bytearray(raw[row * (stride + 1) + 1:(row + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 3] if i >= 3 else 0
            b = prev[i]
            c = prev[i - 3] if i >= 3 else 0
            if f == 1: line[i] = (line[i] + a) & 255
            elif f == 2: line[i] = (line[i] + b) & 255
            elif f == 3: line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        out += line
        prev = line
    return width, height, bytes(out)


def diff(a_path, b_path):
    wa, ha, a = read_png(a_path)
    wb, hb, b = read_png(b_path)
    assert (wa, ha) == (wb, hb), f"sizes differ: {wa}x{ha} and {wb}x{hb}"
    total = sum(abs(x - y) for x, y in zip(a, b))
    over = sum(1 for i in range(0, len(a), 3) if max(abs(a[i + k] - b[i + k]) for k in range(3)) > 32)
    return {"mean_abs": total / len(a), "over_32": over / (wa * ha)}


def same(r):
    """The IG tests' criterion for two frames of one screen and time: a mean |difference| under
    2.0 of 255 and under 0.1 % of pixels off by more than 32."""
    return r["mean_abs"] < 2.0 and r["over_32"] < 0.001


def red_fraction(path):
    """The fraction of pixels clearly red (r > 2 g + 20 and r > 2 b + 20): the obstacle's barrier, a cab's body."""
    w, h, p = read_png(path)
    return sum(1 for i in range(0, len(p), 3) if p[i] > 2 * p[i + 1] + 20 and p[i] > 2 * p[i + 2] + 20) / (w * h)


if __name__ == "__main__":
    print(json.dumps(diff(sys.argv[1], sys.argv[2])))
