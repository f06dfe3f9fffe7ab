#!/usr/bin/env python3
"""Why the ring detector misses on dataset_random: per ring marker shown, the quantities a
miss could come from, measured from the label (not from the detector), split by detected /
missed, with recall per tercile of each.

    python3 docs/results/dataset_random/ring_misses.py SWEEP_OUT [CROPS_DIR] [--unoccluded]

SWEEP_OUT: a `ringsim sweep` output of configs/experiments/dataset_random.yaml (frames.csv
and images/*.json). Quantities, per ring marker:
  diameter_px   fx * ring size / depth (the sheet's side, projected, facing)
  tilt_deg      the drawn tilt (label randomize.markers[].tilt_deg)
  exposure_lxs  drawn illuminance x exposure time (lx s; the paper's 3000 lx x 2 ms is 6)
  defocus_px    thin-lens blur disk fx * (f / N) * |z - s| / (z s) at the marker's depth
  motion_px     largest image displacement of a sheet corner between the shutter's open and
                close poses
  occluded      1 - the label's visible_fraction (the share of its sheet not seen)
  contrast_dn   the image's 95th minus 5th percentile grey level over the ring's central
                square (half the sheet's side, around its projected centre): paper minus ink
CROPS_DIR (optional): a crop around each missed ring, as PNG, for looking at.
--unoccluded: only the rings whose label's visible_fraction is at least 0.99 (whole in view,
behind no distractor), so that the other quantities are seen without occlusion's share.
"""
import csv
import json
import math
import os
import statistics
import sys

import numpy as np


def project(camera, p):
    return np.array([camera["fx"] * p[0] / p[2] + camera["cx"], camera["fy"] * p[1] / p[2] + camera["cy"]])


def corners(pose, half):
    r = np.array(pose["rotation"])
    t = np.array(pose["translation_m"])
    return [r @ np.array([sx * half[0], sy * half[1], 0.0]) + t for sx in (-1, 1) for sy in (-1, 1)]


def quantities(label, m):
    camera = label["camera"]
    marker = label["markers"][m]
    draw = label["randomize"]["markers"][m]
    physics = label.get("camera_physics", {})
    z = marker["cam_from_marker"]["translation_m"][2]
    q = {"diameter_px": camera["fx"] * marker["size_m"] / z, "tilt_deg": draw["tilt_deg"]}
    light = label["randomize"].get("light", {})
    q["exposure_lxs"] = light.get("illuminance_lux", float("nan")) * label["exposure_us"] * 1e-6
    optics = physics.get("optics", {})
    if optics.get("defocus"):
        s, n, f = optics["focus_distance_m"], optics["f_number"], optics["focal_length_mm"] * 1e-3
        q["defocus_px"] = camera["fx"] * (f / n) * abs(z - s) / (z * s)
    else:
        q["defocus_px"] = 0.0
    half = marker["sheet_half_extent_m"]
    if "cam_from_marker_open" in marker:
        a = corners(marker["cam_from_marker_open"], half)
        b = corners(marker["cam_from_marker_close"], half)
        q["motion_px"] = max(np.linalg.norm(project(camera, p) - project(camera, r)) for p, r in zip(a, b))
    else:
        q["motion_px"] = 0.0
    q["occluded"] = 1 - marker.get("visible_fraction", 1.0)
    return q


def main():
    args = [a for a in sys.argv[1:] if a != "--unoccluded"]
    unoccluded = "--unoccluded" in sys.argv[1:]
    out = args[0]
    crops = args[1] if len(args) > 1 else None
    rows = [r for r in csv.DictReader(open(os.path.join(out, "frames.csv")))
            if r["detector"] == "ring" and r["family"] == "ring"]
    records = []
    for r in rows:
        frame, m = int(r["frame"]), int(r["marker"])
        label = json.load(open(os.path.join(out, "images", "%06d.json" % frame)))
        q = quantities(label, m)
        if unoccluded and q["occluded"] > 0.01:
            continue
        import cv2
        image = cv2.imread(os.path.join(out, "images", "%06d.png" % frame), cv2.IMREAD_UNCHANGED)
        c = project(label["camera"], label["markers"][m]["cam_from_marker"]["translation_m"])
        h = max(2, int(0.25 * q["diameter_px"]))
        patch = image[max(0, int(c[1]) - h):int(c[1]) + h, max(0, int(c[0]) - h):int(c[0]) + h]
        q["contrast_dn"] = float(np.percentile(patch, 95) - np.percentile(patch, 5)) if patch.size else float("nan")
        q["detected"] = r["detected"] == "1" and r["wrong_id"] == "0"
        q["frame"], q["marker"] = frame, m
        records.append(q)
        if crops and not q["detected"]:
            import cv2
            os.makedirs(crops, exist_ok=True)
            image = cv2.imread(os.path.join(out, "images", "%06d.png" % frame), cv2.IMREAD_UNCHANGED)
            c = project(label["camera"], label["markers"][m]["cam_from_marker"]["translation_m"])
            h = int(max(24, q["diameter_px"]))
            x0, y0 = max(0, int(c[0]) - h), max(0, int(c[1]) - h)
            crop = image[y0:int(c[1]) + h, x0:int(c[0]) + h]
            cv2.imwrite(os.path.join(crops, "%06d_m%d.png" % (frame, m)),
                        cv2.resize(crop, None, fx=4, fy=4, interpolation=cv2.INTER_NEAREST))
    hit = [q for q in records if q["detected"]]
    miss = [q for q in records if not q["detected"]]
    print("ring markers shown: %d, detected %d, missed %d" % (len(records), len(hit), len(miss)))
    print("| quantity | median, detected | median, missed | recall by tercile (low / mid / high) |")
    print("|---|---|---|---|")
    for key in ("diameter_px", "tilt_deg", "exposure_lxs", "contrast_dn", "defocus_px", "motion_px", "occluded"):
        values = sorted(q[key] for q in records)
        cut = [values[len(values) // 3], values[2 * len(values) // 3]]
        terciles = [[q for q in records if q[key] < cut[0]], [q for q in records if cut[0] <= q[key] < cut[1]],
                    [q for q in records if q[key] >= cut[1]]]
        recall = " / ".join("%d/%d" % (sum(q["detected"] for q in t), len(t)) for t in terciles)
        print("| %s | %.3g | %.3g | %s (cuts %.3g, %.3g) |" % (
            key, statistics.median(q[key] for q in hit) if hit else float("nan"),
            statistics.median(q[key] for q in miss) if miss else float("nan"), recall, cut[0], cut[1]))
    print("\nmissed rings:")
    for q in sorted(miss, key=lambda q: q["diameter_px"]):
        print("  frame %d marker %d: %.0f px, tilt %.0f, %.2f lx s, contrast %.0f DN, defocus %.1f px, motion %.1f px, occluded %.2f" % (
            q["frame"], q["marker"], q["diameter_px"], q["tilt_deg"], q["exposure_lxs"], q["contrast_dn"], q["defocus_px"],
            q["motion_px"], q["occluded"]))


if __name__ == "__main__":
    main()
