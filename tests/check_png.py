#!/usr/bin/env python3
"""check_png.py FILE WIDTH HEIGHT: FILE is a PNG of WIDTH x HEIGHT that shows something: at least 2 % of
its pixels differ from the most common colour (the background) and it has at least 16 colours. Pure Python
(zlib), so the test needs no imaging library."""
import struct
import sys
import zlib
from collections import Counter


def pixels(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"FAIL png: {path} is not a PNG")
    pos, idat, ihdr = 8, b"", None
    while pos < len(data):
        n, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + n]
        if kind == b"IHDR":
            ihdr = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + n
    w, h, depth, ctype = ihdr[:4]
    if depth != 8 or ctype not in (2, 6):
        raise SystemExit(f"FAIL png: {path}: bit depth {depth}, colour type {ctype} not handled")
    bpp = 3 if ctype == 2 else 4
    raw, stride = zlib.decompress(idat), w * bpp
    prev, rows, i = bytearray(stride), [], 0
    for _ in range(h):
        f, line = raw[i], bytearray(raw[i + 1:i + 1 + stride])
        i += 1 + stride
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1: line[x] = (line[x] + a) & 255
            elif f == 2: line[x] = (line[x] + b) & 255
            elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(bytes(line))
        prev = line
    return w, h, bpp, rows


def main():
    path, want_w, want_h = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
    w, h, bpp, rows = pixels(path)
    if (w, h) != (want_w, want_h):
        print(f"FAIL png: {path} is {w}x{h}, expected {want_w}x{want_h}")
        return 1
    counts = Counter()
    for r in rows[::4]:  # every 4th row and column: enough to tell a blank page
        for x in range(0, len(r), 4 * bpp):
            counts[r[x:x + 3]] += 1
    total = sum(counts.values())
    background = counts.most_common(1)[0][1]
    if len(counts) < 16 or total - background < 0.02 * total:
        print(f"FAIL png: {path} looks blank ({len(counts)} colours, {100 * (total - background) / total:.2f} % non-background)")
        return 1
    print(f"ok   {path}: {w}x{h}, {len(counts)} colours, {100 * (total - background) / total:.1f} % non-background")
    return 0


if __name__ == "__main__":
    sys.exit(main())
