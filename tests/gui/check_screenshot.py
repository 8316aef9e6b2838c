#!/usr/bin/python3
"""Checks a screenshot of `voltune-head gui` (tests/gui/gui_demo_test.sh).

Usage: check_screenshot.py SHOT.png [--empty-preview]
       (reads SHOT.png.json, the layout the GUI wrote)

- the window is not blank or a single colour;
- the wall preview (where the plot does not cover it) shows the volume: many
  pixels that are neither the black background nor the overlays' node colours,
  in many different colours;
  with --empty-preview the opposite: (almost) nothing but the background and
  the overlays (a fully transparent transfer function, tests/gui/tf_editor_test.sh);
- the plot area holds poly-lines in the node colours (at least three nodes).

Only the standard library and numpy: the PNG is decoded here (zlib + filters).
"""
import json
import struct
import sys
import zlib

import numpy as np


def read_png(path):
    data = open(path, "rb").read()
    if data[:8] != b"\x89PNG\r\n\x1a\n":
        raise SystemExit(f"{path}: not a PNG")
    pos, idat, width = 8, [], None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos:pos + 4])
        kind = data[pos + 4:pos + 8]
        body = data[pos + 8:pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            if depth != 8 or colour not in (2, 6) or interlace != 0:
                raise SystemExit(f"{path}: only 8-bit RGB/RGBA, non-interlaced PNGs are read here")
            bpp = 4 if colour == 6 else 3
        elif kind == b"IDAT":
            idat.append(body)
        elif kind == b"IEND":
            break
    raw = zlib.decompress(b"".join(idat))
    stride = width * bpp
    out = np.zeros((height, stride), dtype=np.uint8)
    prev = bytearray(stride)
    for y in range(height):
        start = y * (stride + 1)
        ftype = raw[start]
        line = bytearray(raw[start + 1:start + 1 + stride])
        if ftype == 1:  # Sub
            a = np.frombuffer(bytes(line), dtype=np.uint8).reshape(width, bpp)
            line = bytearray(np.cumsum(a, axis=0, dtype=np.uint8).tobytes())
        elif ftype == 2:  # Up
            line = bytearray((np.frombuffer(bytes(line), np.uint8) + np.frombuffer(bytes(prev), np.uint8)).tobytes())
        elif ftype == 3:  # Average
            for i in range(stride):
                left = line[i - bpp] if i >= bpp else 0
                line[i] = (line[i] + ((left + prev[i]) >> 1)) & 0xFF
        elif ftype == 4:  # Paeth
            for i in range(stride):
                a = line[i - bpp] if i >= bpp else 0
                b = prev[i]
                c = prev[i - bpp] if i >= bpp else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pred = a if (pa <= pb and pa <= pc) else (b if pb <= pc else c)
                line[i] = (line[i] + pred) & 0xFF
        elif ftype != 0:
            raise SystemExit(f"{path}: bad PNG filter {ftype} in row {y}")
        out[y] = np.frombuffer(bytes(line), dtype=np.uint8)
        prev = line
    return out.reshape(height, width, bpp)[:, :, :3].astype(np.int32)


def region(img, rect):
    x, y, w, h = rect
    return img[max(0, y):y + h, max(0, x):x + w]


def main():
    path = sys.argv[1]
    empty_preview = "--empty-preview" in sys.argv[2:]
    layout = json.load(open(path + ".json"))
    img = read_png(path)
    h, w, _ = img.shape
    failures = []
    print(f"check_screenshot: {path} {w}x{h}")

    colours = np.unique(img.reshape(-1, 3), axis=0)
    print(f"  window: {len(colours)} distinct colours")
    if len(colours) < 50:
        failures.append(f"the window has only {len(colours)} colours (blank or single-coloured)")

    palette = np.array(layout["node_colours"], dtype=np.int32)

    def near_palette(pixels, tol):
        d = np.abs(pixels[..., None, :] - palette[None, None, :, :]).max(axis=-1)  # (h, w, nodes)
        return d <= tol

    # The preview, minus the plot window (which covers part of it).
    px, py, pw, ph = layout["preview"]
    mask = np.zeros((h, w), dtype=bool)
    mask[py:py + ph, px:px + pw] = True
    if layout.get("plot_window"):
        qx, qy, qw, qh = layout["plot_window"]
        mask[max(0, qy):qy + qh, max(0, qx):qx + qw] = False
    pixels = img[mask]
    if len(pixels) == 0:
        failures.append("no preview area is visible")
    else:
        brightness = pixels.max(axis=1)
        overlay = near_palette(pixels[None, :, :], 60)[0].any(axis=1)
        volume = (brightness > 35) & ~overlay
        distinct = len(np.unique(pixels[volume], axis=0)) if volume.any() else 0
        frac = volume.mean()
        print(f"  preview: {len(pixels)} px visible, {100 * frac:.1f}% volume-like, {distinct} distinct colours there")
        if empty_preview:
            # The overlays' text and anti-aliased borders stay: a few %, in few colours.
            if frac > 0.02 or distinct > 64:
                failures.append(f"the preview should show only the background ({100 * frac:.2f}% volume-like "
                                f"pixels, {distinct} colours)")
        elif frac < 0.02 or distinct < 200:
            failures.append(f"the preview shows no volume ({100 * frac:.2f}% volume-like pixels, {distinct} colours)")

    if not layout.get("plot"):
        failures.append("the plot is not on screen")
    else:
        plot = region(img, layout["plot"])
        hits = near_palette(plot, 40)
        per_node = hits.reshape(-1, len(palette)).sum(axis=0)
        print(f"  plot: {plot.shape[1]}x{plot.shape[0]} px, node-colour pixels per node {per_node.tolist()}, "
              f"{layout['lines']} lines on {layout['visible_axes']} axes")
        if (per_node >= 150).sum() < 3:
            failures.append(f"the plot has no poly-lines in the node colours (pixels per node: {per_node.tolist()})")

    for f in failures:
        print(f"check_screenshot: FAIL: {f}")
    if not failures:
        print("check_screenshot: ok")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
