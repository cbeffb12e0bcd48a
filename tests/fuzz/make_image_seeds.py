#!/usr/bin/env python3
"""Writes the committed image seeds of the fuzz targets `image` and `blob_pixels` (docs/fuzzing.md), small on
purpose: a 24 x 24 linear scene (a dim background and one bright disc, the lamp) as an uncompressed OpenEXR (FLOAT
B G R), a flat Radiance .hdr (RGBE), an 8-bit RGB PNG (a bracket exposure), and the same pixels as blob_pixels
input (2 size bytes, a flags byte, float32 B G R). Standard library only. Usage: make_image_seeds.py CORPUS_DIR"""
import math
import os
import struct
import sys
import zlib

W = H = 24


def scene():
    """Linear radiance per pixel (B, G, R): background 0.01, a disc of radius 3 px at (12.3, 10.6) of 40."""
    px = []
    for y in range(H):
        for x in range(W):
            v = 40.0 if math.hypot(x - 12.3, y - 10.6) <= 3.0 else 0.01
            px.append((v * 0.9, v, v * 1.1))
    return px


def exr(px):
    def attr(name, kind, data):
        return name.encode() + b"\0" + kind.encode() + b"\0" + struct.pack("<i", len(data)) + data

    chlist = b"".join(c.encode() + b"\0" + struct.pack("<iB3xii", 2, 0, 1, 1) for c in "BGR") + b"\0"
    box = struct.pack("<iiii", 0, 0, W - 1, H - 1)
    header = (b"\x76\x2f\x31\x01" + struct.pack("<i", 2) + attr("channels", "chlist", chlist) +
              attr("compression", "compression", b"\0") + attr("dataWindow", "box2i", box) +
              attr("displayWindow", "box2i", box) + attr("lineOrder", "lineOrder", b"\0") +
              attr("pixelAspectRatio", "float", struct.pack("<f", 1.0)) +
              attr("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0)) +
              attr("screenWindowWidth", "float", struct.pack("<f", 1.0)) + b"\0")
    lines = []
    for y in range(H):
        row = px[y * W:(y + 1) * W]
        data = b"".join(struct.pack("<%df" % W, *[p[c] for p in row]) for c in range(3))  # B, G, R planes
        lines.append(struct.pack("<ii", y, len(data)) + data)
    table_at = len(header) + 8 * H
    offsets, at = [], table_at
    for line in lines:
        offsets.append(at)
        at += len(line)
    return header + b"".join(struct.pack("<Q", o) for o in offsets) + b"".join(lines)


def rgbe(r, g, b):
    m = max(r, g, b)
    if m < 1e-32:
        return bytes(4)
    e = math.frexp(m)[1]
    f = math.ldexp(1.0, -e) * 256.0
    return bytes([int(r * f), int(g * f), int(b * f), e + 128])


def hdr(px):
    head = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y %d +X %d\n" % (H, W)
    return head + b"".join(rgbe(p[2], p[1], p[0]) for p in px)


def png(px):
    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    raw = b""
    for y in range(H):
        raw += b"\0" + bytes(min(255, int(255 * px[y * W + x][2 - c] / 40.0 + 8)) for x in range(W) for c in range(3))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", W, H, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def pixels(px):
    # blob_pixels: size = 8 + byte % 64, so 16 gives 24.
    return bytes([W - 8, H - 8, 0]) + b"".join(struct.pack("<3f", *p) for p in px)


def main():
    out = sys.argv[1]
    px = scene()
    for folder, name, data in [("image", "valid-lamp-24px.exr", exr(px)), ("image", "valid-lamp-24px.hdr", hdr(px)),
                               ("image", "valid-bracket-24px.png", png(px)),
                               ("blob_pixels", "valid-lamp-24px.bin", pixels(px))]:
        os.makedirs(os.path.join(out, folder), exist_ok=True)
        with open(os.path.join(out, folder, name), "wb") as f:
            f.write(data)


if __name__ == "__main__":
    main()
