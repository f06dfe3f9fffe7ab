#!/usr/bin/env python3
"""Figures of a randomised sweep (configs/experiments/dataset_random.yaml), Python stdlib only.

  python3 docs/results/dataset_random/make_figures.py SWEEP_DIR OUT_DIR

Writes OUT_DIR/contact_sheet.png (the first 100 frames as thumbnails with every in-image
keypoint drawn as a cross), OUT_DIR/hist_*.svg (the distributions actually drawn, read from
the labels' "randomize" records and visible fractions) and OUT_DIR/recall.md (each
detector's recall from frames.csv: matched truth markers of its family over all of them,
with a Wilson 95 % interval, by image size and by visible fraction; the median translation
error of the posed ones; the false positives).
"""
import csv
import glob
import json
import math
import os
import struct
import sys
import zlib


def read_png_grey(path):
    """8- or 16-bit greyscale, non-interlaced PNG -> (width, height, rows of 0..255)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert colour == 0 and interlace == 0 and depth in (8, 16), path
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    bpp = depth // 8
    stride = width * bpp
    rows, previous = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - bpp] if i >= bpp else 0
            b = previous[i]
            c = previous[i - bpp] if i >= bpp else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        previous = line
        rows.append(line if bpp == 1 else bytearray(line[2 * x] for x in range(width)))
    return width, height, rows


def write_png_grey(path, width, height, rows):
    raw = b"".join(b"\x00" + bytes(r) for r in rows)

    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)

    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 0, 0, 0, 0)) +
                chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))


def contact_sheet(labels, images_dir, out_path, columns=10, thumb_w=160, thumb_h=120, frames=100):
    """The first `frames` frames as thumbnails (each thumbnail pixel the mean of at most 4 x 4
    of the pixels it covers) with each keypoint a white cross."""
    shown = labels[:frames]
    rows_n = (len(shown) + columns - 1) // columns
    sheet = [bytearray(thumb_w * columns) for _ in range(thumb_h * rows_n)]
    for n, label in enumerate(shown):
        w, h, img = read_png_grey(os.path.join(images_dir, label["image"]))
        scale = max(w / thumb_w, h / thumb_h)
        ox, oy = (n % columns) * thumb_w, (n // columns) * thumb_h
        for ty in range(thumb_h):
            y0, y1 = int(ty * scale), int((ty + 1) * scale)
            if y0 >= h:
                break
            for tx in range(thumb_w):
                x0, x1 = int(tx * scale), int((tx + 1) * scale)
                if x0 >= w:
                    break
                total, count = 0, 0
                for y in range(y0, min(y1, h), max(1, (y1 - y0) // 4)):
                    r = img[y]
                    for x in range(x0, min(x1, w), max(1, (x1 - x0) // 4)):
                        total += r[x]
                        count += 1
                sheet[oy + ty][ox + tx] = total // max(count, 1)
        for marker in label["markers"]:
            for k in marker["keypoints"]:
                if not k.get("in_image") or k.get("image_px") is None:
                    continue
                kx, ky = int(round(k["image_px"][0] / scale)), int(round(k["image_px"][1] / scale))
                for d in range(-2, 3):
                    for (px, py, v) in ((kx + d, ky, 255), (kx, ky + d, 255)):
                        if 0 <= px < thumb_w and 0 <= py < thumb_h:
                            sheet[oy + py][ox + px] = v
        for x in range(thumb_w):  # a dark frame line between thumbnails
            sheet[oy][ox + x] = 0
        for y in range(thumb_h):
            sheet[oy + y][ox] = 0
    write_png_grey(out_path, thumb_w * columns, thumb_h * rows_n, sheet)
    return len(shown)


def histogram_svg(path, values, title, unit, bins=20, log=False):
    lo, hi = min(values), max(values)
    if log:
        lo, hi = math.log10(lo), math.log10(hi)
    hi = hi if hi > lo else lo + 1
    counts = [0] * bins
    for v in values:
        x = math.log10(v) if log else v
        counts[min(bins - 1, int((x - lo) / (hi - lo) * bins))] += 1
    w, h, m = 480, 260, 40
    top = max(counts)
    bars = []
    for i, c in enumerate(counts):
        bw = (w - 2 * m) / bins
        bh = (h - 2 * m) * c / top
        bars.append('<rect x="%.1f" y="%.1f" width="%.1f" height="%.1f" fill="#1f77b4"/>' %
                    (m + i * bw, h - m - bh, bw - 1, bh))
    label = (lambda x: "%.3g" % (10 ** x)) if log else (lambda x: "%.3g" % x)
    ticks = "".join('<text x="%.1f" y="%d" font-size="11" text-anchor="middle">%s</text>' %
                    (m + t * (w - 2 * m) / 4, h - m + 15, label(lo + t * (hi - lo) / 4)) for t in range(5))
    svg = ('<svg xmlns="http://www.w3.org/2000/svg" width="%d" height="%d" font-family="sans-serif">'
           '<rect width="100%%" height="100%%" fill="white"/>'
           '<text x="%d" y="20" font-size="14">%s (n = %d)</text>%s'
           '<line x1="%d" y1="%d" x2="%d" y2="%d" stroke="black"/>%s'
           '<text x="%d" y="%d" font-size="11" text-anchor="middle">%s%s</text>'
           '<text x="12" y="%d" font-size="11" transform="rotate(-90 12 %d)">count (max %d)</text></svg>\n') % (
        w, h, m, title, len(values), "".join(bars), m, h - m, w - m, h - m, ticks, w // 2, h - 6, unit,
        " (log axis)" if log else "", h // 2, h // 2, top)
    open(path, "w").write(svg)


def wilson(hits, n, z=1.96):
    """Wilson score 95 % interval of a proportion."""
    if n == 0:
        return 0.0, 1.0
    p = hits / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return centre - half, centre + half


def main():
    sweep, out = sys.argv[1], sys.argv[2]
    os.makedirs(out, exist_ok=True)
    images = os.path.join(sweep, "images")
    labels = [json.load(open(p)) for p in sorted(glob.glob(os.path.join(images, "[0-9]*.json")))]
    distance, tilt, lux, visible, exposure, travel = [], [], [], [], [], []
    per_frame = []
    for label in labels:
        r = label["randomize"]
        per_frame.append(len(label["markers"]))
        for m, d in zip(label["markers"], r["markers"]):
            distance.append(d["distance_m"])
            tilt.append(d["tilt_deg"])
            visible.append(m["visible_fraction"])
        lux.append(r["light"]["illuminance_lux"])
        exposure.append(r["exposure_us"])
        if "motion_travel_px" in r:
            travel.append(r["motion_travel_px"])
    histogram_svg(os.path.join(out, "hist_distance.svg"), distance, "Marker distance", "m")
    histogram_svg(os.path.join(out, "hist_tilt.svg"), tilt, "Marker tilt (normal vs. line to camera)", "deg")
    histogram_svg(os.path.join(out, "hist_light.svg"), lux, "Illuminance", "lx", log=True)
    histogram_svg(os.path.join(out, "hist_visible_fraction.svg"), visible, "Visible fraction (label)", "", bins=10)
    histogram_svg(os.path.join(out, "hist_exposure.svg"), exposure, "Exposure", "us", log=True)
    if travel:
        histogram_svg(os.path.join(out, "hist_motion_travel.svg"), travel,
                      "Largest sheet travel over the shutter", "px")
    shown = contact_sheet(labels, images, os.path.join(out, "contact_sheet.png"))
    # Recall: frames.csv rows of a real truth marker (marker >= 0) that were detected, with a
    # Wilson 95 % interval, split by image width and by the label's visible fraction (the share
    # of the sheet in view and not behind a distractor).
    # The image width from each frame's label (frames.csv's width_px of sweeps before the
    # randomised frames' own cameras went into it holds the base scene's).
    width_of = {int(os.path.basename(l["image"]).split(".")[0]): l["camera"]["width"] for l in labels}
    rows = {}
    false_positives = {}
    with open(os.path.join(sweep, "frames.csv")) as f:
        for row in csv.DictReader(f):
            det = row["detector"]
            if int(row["marker"]) < 0:
                continue
            false_positives[det] = false_positives.get(det, 0) + int(row["false_positives"] or 0)
            rows.setdefault(det, []).append(row)
    with open(os.path.join(out, "recall.md"), "w") as f:
        f.write("| detector | markers shown | detected | recall [95 % interval] | 640 x 480 | 1280 x 1024 "
                "| visible >= 0.99 | 0.5-0.99 | < 0.5 | t err median [mm] | false positives |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|\n")
        for det in sorted(rows):
            r = rows[det]
            found = [x for x in r if int(x["detected"])]
            errors = sorted(float(x["err_t_mm"]) for x in found if x["has_pose"] == "1" and x["err_t_mm"])
            def part(subset):
                hits = sum(int(x["detected"]) for x in subset)
                return "%d/%d" % (hits, len(subset)) if subset else "-"
            def visible(x):
                return float(x["visible_fraction"]) if x["visible_fraction"] else 0.0
            whole = [x for x in r if visible(x) >= 0.99]
            part_visible = [x for x in r if 0.5 <= visible(x) < 0.99]
            hidden = [x for x in r if visible(x) < 0.5]
            lo, hi = wilson(len(found), len(r))
            f.write("| %s | %d | %d | %.3f [%.3f, %.3f] | %s | %s | %s | %s | %s | %s | %d |\n" % (
                det, len(r), len(found), len(found) / len(r), lo, hi,
                part([x for x in r if width_of[int(x["frame"])] == 640]),
                part([x for x in r if width_of[int(x["frame"])] == 1280]),
                part(whole), part(part_visible), part(hidden), "%.3g" % errors[len(errors) // 2] if errors else "-",
                false_positives.get(det, 0)))
    print("%d frames, %d markers (%.2f per frame), contact sheet of %d" %
          (len(labels), len(distance), len(distance) / max(len(labels), 1), shown))


if __name__ == "__main__":
    main()
