#!/usr/bin/env python3
"""Fails unless a screenshot's region right of LEFT pixels is drawn on:
at least 1 % of its pixels differ from its most common colour (the
background) and they take at least 16 colours. Reads 8-bit RGB(A)
non-interlaced PNGs (what Chromium writes) with the standard library.
    canvas_not_blank.py SHOT.png LEFT
"""
import collections
import struct
import sys
import zlib


def read_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        sys.exit(f"FAIL: {path}: not a PNG")
    pos, idat, header = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    width, height, depth, colour, _, _, interlace = header
    if depth != 8 or colour not in (2, 6) or interlace:
        sys.exit(f"FAIL: {path}: a PNG this check does not read (depth {depth}, colour type {colour})")
    channels = 3 if colour == 2 else 4
    raw, stride = zlib.decompress(idat), width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        kind = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if kind == 1:
                line[i] = (line[i] + a) & 255
            elif kind == 2:
                line[i] = (line[i] + b) & 255
            elif kind == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif kind == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, channels, rows


def main():
    path, left = sys.argv[1], int(sys.argv[2])
    width, height, channels, rows = read_png(path)
    if width <= left:
        sys.exit(f"FAIL: {path}: {width} px wide, no canvas right of {left} px")
    counts = collections.Counter()
    for line in rows:
        for x in range(left, width):
            counts[bytes(line[x * channels:x * channels + 3])] += 1
    total = sum(counts.values())
    background, most = counts.most_common(1)[0]
    drawn = total - most
    if drawn < 0.01 * total or len(counts) < 16:
        sys.exit(f"FAIL: {path}: the canvas is blank ({drawn} of {total} pixels off the background "
                 f"#{background.hex()}, {len(counts)} colours)")
    print(f"canvas drawn: {100.0 * drawn / total:.1f} % of its pixels off the background, {len(counts)} colours")


main()
