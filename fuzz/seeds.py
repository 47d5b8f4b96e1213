#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz targets (fuzz/seeds/<target>/) from
the repository's examples and a few hand-made inputs. Run from fuzz/:
`python3 seeds.py`. The seeds are committed; corpora grown by runs are not
(corpus/ is ignored)."""
import base64
import glob
import json
import os
import struct
import zlib

ROOT = os.path.dirname(os.path.abspath(__file__))
examples = [json.load(open(f)) for f in sorted(glob.glob(os.path.join(ROOT, "..", "examples", "*.json")))]


def write(target, name, data):
    d = os.path.join(ROOT, "seeds", target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def small(req):
    """Examples with big maps shrink to keep seeds short."""
    return len(json.dumps(req)) < 20000


for i, req in enumerate(examples):
    if small(req):
        write("plan_request", f"example-{i}", json.dumps(req))
        write("map_json", f"example-{i}", json.dumps(req["map"]))
write("plan_request", "stored", json.dumps({"map": {"id": "m"}, "start": [1, 1], "goal": [2, 2]}))
write("map_json", "costmap", json.dumps({"format": "costmap", "metadata": {"resolution": 0.5, "size_x": 3, "size_y": 2,
      "origin": {"position": {"x": 0, "y": 0}}}, "data": [0, 10, 253, 255, 0, 1]}))
write("map_json", "grid3d", json.dumps({"format": "grid", "size": [2, 2, 2], "cells": [0, 100, -1, 0, 0, 0, 0, 50]}))

for i, (w, h, cells) in enumerate([(3, 2, [0, 100, -1, 0, 50, 0]), (4, 4, [0] * 16), (2, 1, [100, 100])]):
    text = base64.b64encode(bytes(c & 0xFF for c in cells)).decode()
    write("grid_base64", f"seed-{i}", bytes([w - 1, h - 1]) + text.encode())


def pgm(binary, w, h, maxval, pixels):
    head = f"{w} {h}\n# a comment\n{maxval}\n"
    if binary:
        width = 1 if maxval < 256 else 2
        body = b"".join(p.to_bytes(width, "big") for p in pixels)
        return head.encode() + body
    return (head + " ".join(map(str, pixels)) + "\n").encode()


px = [0, 128, 255, 200, 10, 254]
for how in range(6):
    write("pgm", f"p5-{how}", bytes([how * 2]) + b"\n" + pgm(True, 3, 2, 255, px))
    write("pgm", f"p2-{how}", bytes([how * 2 + 1]) + b"\n" + pgm(False, 3, 2, 255, px))
write("pgm", "p5-16bit", bytes([0]) + b"\n" + pgm(True, 3, 2, 65535, [p * 257 for p in px]))


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png(w, h, colour, depth, rows, extra=b""):
    raw = b"".join(b"\x00" + r for r in rows)
    return (chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, depth, colour, 0, 0, 0)) + extra
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


for how in range(3):
    write("png", f"gray-{how}", bytes([how]) + png(3, 2, 0, 8, [bytes([0, 128, 255]), bytes([200, 10, 254])]))
write("png", "rgba", bytes([1]) + png(2, 1, 6, 8, [bytes([255, 0, 0, 255, 0, 0, 0, 128])]))
write("png", "palette", bytes([0]) + png(2, 1, 3, 8, [bytes([0, 1])], chunk(b"PLTE", bytes([0, 0, 0, 255, 255, 255]))
                                         + chunk(b"tRNS", bytes([255, 0]))))
write("png", "gray16", bytes([4]) + png(1, 1, 0, 16, [bytes([0x80, 0x00])]))

for f in sorted(glob.glob(os.path.join(ROOT, "..", "assets", "maps", "nav2", "*.yaml"))):
    write("map_yaml", os.path.basename(f), open(f, "rb").read())
write("map_yaml", "full", "image: m.pgm\nresolution: 0.05\norigin: [-1.0, 2.5, 0.0]\nnegate: 1\n"
      "occupied_thresh: 0.65\nfree_thresh: 0.196\nmode: scale\n")

batches = [
    {"type": "map_patch", "x": 3, "y": 2, "width": 2, "height": 2, "data": [100, 0, -1, 40]},
    [{"type": "robot", "position": [2.0, 1.5]}, {"type": "goal", "position": [9.0, 6.0]}],
    {"type": "obstacles", "remove": ["circles/0"], "add": [{"id": "b", "rectangle": [1, 1, 2, 2]}]},
    {"type": "map_patch", "x": 1, "y": 1, "z": 1, "width": 2, "height": 1, "depth": 1, "data": [100, 100]},
    [{"type": "obstacles", "add": [{"id": "c", "circle": [3, 3, 1]}]}, {"type": "robot", "position": [1, 1]}],
]
for i, b in enumerate(batches):
    for which in range(3):
        write("session_updates", f"batch-{i}-{which}", bytes([which]) + json.dumps(b).encode())
        key = "updates" if isinstance(b, list) else "update"
        write("stream_message", f"msg-{i}-{which}", bytes([which]) + json.dumps({"seq": i, key: b}).encode())
