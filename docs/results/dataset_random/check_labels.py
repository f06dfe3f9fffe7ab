#!/usr/bin/env python3
"""Checks a randomised sweep's labels and its BOP and COCO exports against geometry computed
here from each label's poses and camera, not from the renderer's buffers.

  /usr/bin/python3 docs/results/dataset_random/check_labels.py SWEEP_DIR BOP_DIR COCO_DIR

- Distinct poses: no two markers of the sweep share a cam_from_marker.
- Masks: for every marker that no distractor plane can cover, the BOP export's mask_visib
  (the EXR's per-pixel marker index) against the pixel centres whose ray meets the marker's
  sheet (the label's pose and sheet_half_extent_m): intersection over union >= 0.99.
- Keypoints: a COCO keypoint whose pixel ray meets a distractor quad (the label's
  randomize.distractors corners, shrunk by 3 %) in front of the marker is v = 1; one whose
  ray misses every quad grown by 3 % (or meets it behind the marker) is v = 2.
Prints the counts and each failure, and exits 1 on any failure. Needs numpy and OpenCV (for
reading the mask PNGs); handles cameras without lens distortion only, and says so otherwise.
"""
import glob
import json
import os
import sys

import cv2
import numpy as np

IOU_MIN = 0.99
QUAD_MARGIN = 0.03  # fraction of a distractor quad's size, as tests/randomize_photo_test.cc


def pose(j):
    return np.array(j["rotation"], dtype=float), np.array(j["translation_m"], dtype=float)


def pixel_rays(camera, xs, ys):
    """Unit-z rays (x_n, y_n, 1) through pixel centres (integer coordinates)."""
    return np.stack([(xs - camera["cx"]) / camera["fx"], (ys - camera["cy"]) / camera["fy"], np.ones_like(xs)], -1)


def hits_quad(d, quad, grow):
    """Ray parameter s (point s * d) where rays d meet the convex quad, NaN where they miss."""
    q = np.array(quad, dtype=float)
    n = np.cross(q[1] - q[0], q[3] - q[0])
    dn = d @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        s = np.where(np.abs(dn) > 1e-12, (q[0] @ n) / dn, np.nan)
    p = s[..., None] * d
    centre = q.mean(0)
    inside = s > 0
    for i in range(4):
        a = centre + (1 + grow) * (q[i] - centre)
        b = centre + (1 + grow) * (q[(i + 1) % 4] - centre)
        inside &= (np.cross(b - a, p - a) @ n) >= 0
    return np.where(inside, s, np.nan)


def sheet_depth(d, rotation, translation, half):
    """Ray parameter where rays d meet the marker's sheet, NaN off it."""
    normal = rotation[:, 2]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = (normal @ translation) / (d @ normal)
    local = (s[..., None] * d - translation) @ rotation  # R^T (p - t)
    on = (s > 0) & (np.abs(local[..., 0]) <= half[0]) & (np.abs(local[..., 1]) <= half[1])
    return np.where(on, s, np.nan)


def main():
    sweep, bop, coco_dir = sys.argv[1:4]
    label_paths = sorted(glob.glob(os.path.join(sweep, "images", "[0-9]*.json")))
    labels = [json.load(open(p)) for p in label_paths]
    failures = []
    # Distinct poses.
    seen = set()
    markers = 0
    for label in labels:
        for m in label["markers"]:
            key = tuple(np.round(np.concatenate([np.ravel(m["cam_from_marker"]["rotation"]),
                                                 m["cam_from_marker"]["translation_m"]]), 12))
            markers += 1
            if key in seen:
                failures.append("%s: a pose seen before" % label["image"])
            seen.add(key)
    print("%d frames, %d markers, %d distinct poses" % (len(labels), markers, len(seen)))

    # Masks of markers no distractor can cover. BOP's scene_gt lists a frame's markers in
    # label order (matched here by translation as a check).
    scene_dirs = sorted(glob.glob(os.path.join(bop, "*", "[0-9]*")))
    if len(scene_dirs) != 1:
        sys.exit("check_labels: expected one BOP scene folder under %s, found %d" % (bop, len(scene_dirs)))
    scene_dir = scene_dirs[0]
    scene_gt = json.load(open(os.path.join(scene_dir, "scene_gt.json")))
    ious, covered_markers = [], 0
    for label_path, label in zip(label_paths, labels):
        camera = label["camera"]
        if any(abs(k) > 0 for k in camera["distortion"]):
            sys.exit("check_labels: %s has lens distortion, which this check does not model" % label_path)
        frame = int(os.path.basename(label_path)[:-5])
        gts = scene_gt.get(str(frame), [])
        w, h = camera["width"], camera["height"]
        ys, xs = np.mgrid[0:h, 0:w].astype(float)
        d = pixel_rays(camera, xs, ys)
        quads = [q["corners_cam_m"] for q in label["randomize"].get("distractors", [])]
        for gt_index, gt in enumerate(gts):
            t_mm = np.array(gt["cam_t_m2c"])
            match = [i for i, m in enumerate(label["markers"])
                     if np.allclose(np.array(m["cam_from_marker"]["translation_m"]) * 1000, t_mm, atol=1e-6)]
            if len(match) != 1:
                failures.append("frame %d: BOP gt %d matches %d label markers" % (frame, gt_index, len(match)))
                continue
            m = label["markers"][match[0]]
            rotation, translation = pose(m["cam_from_marker"])
            s = sheet_depth(d, rotation, translation, np.array(m["sheet_half_extent_m"]))
            sheet = ~np.isnan(s)
            if not sheet.any():
                continue
            coverable = False
            for q in quads:
                sq = hits_quad(d, q, QUAD_MARGIN)
                coverable |= bool(np.any(sheet & ~np.isnan(sq) & (sq < np.nan_to_num(s, nan=np.inf))))
            if coverable:
                covered_markers += 1
                continue
            mask_path = os.path.join(scene_dir, "mask_visib", "%06d_%06d.png" % (frame, gt_index))
            mask = cv2.imread(mask_path, cv2.IMREAD_UNCHANGED)
            if mask is None:
                failures.append("%s: missing" % mask_path)
                continue
            visible = mask > 0
            iou = np.count_nonzero(visible & sheet) / np.count_nonzero(visible | sheet)
            ious.append(iou)
            if iou < IOU_MIN:
                failures.append("frame %d marker %d: mask IoU %.4f < %.2f" % (frame, match[0], iou, IOU_MIN))
    if ious:
        print("masks: %d unoccluded markers, IoU min %.4f, median %.4f; %d markers a distractor can cover "
              "left out" % (len(ious), min(ious), float(np.median(ious)), covered_markers))

    # COCO keypoint visibility.
    coco = json.load(open(os.path.join(coco_dir, "annotations.json")))
    by_frame = {int(os.path.basename(p)[:-5]): l for p, l in zip(label_paths, labels)}
    file_to_frame = {img["id"]: img["ringsim_frame"] for img in coco["images"]}
    occluded = free = 0
    for a in coco["annotations"]:
        frame = file_to_frame[a["image_id"]]
        label = by_frame[frame]
        camera = label["camera"]
        m = label["markers"][a["ringsim_marker"]["label_index"]]
        rotation, translation = pose(m["cam_from_marker"])
        normal = rotation[:, 2]
        quads = [q["corners_cam_m"] for q in label["randomize"].get("distractors", [])]
        kp = a["keypoints"]
        for k in range(len(kp) // 3):
            v = kp[3 * k + 2]
            if v == 0:
                continue
            # COCO's keypoint is in pixel-corner coordinates; the ray of its pixel centre.
            px = np.array([np.round(kp[3 * k] - 0.5), np.round(kp[3 * k + 1] - 0.5)])
            ray = pixel_rays(camera, px[0:1], px[1:2])
            marker_s = (normal @ translation) / float(ray[0] @ normal)
            surely_covered = any((lambda s: not np.isnan(s) and s < 0.95 * marker_s)(hits_quad(ray, q, -QUAD_MARGIN)[0])
                                 for q in quads)
            surely_free = all((lambda s: np.isnan(s) or s >= marker_s)(hits_quad(ray, q, QUAD_MARGIN)[0]) for q in quads)
            if surely_covered:
                occluded += 1
                if v != 1:
                    failures.append("frame %d marker %d keypoint %d: behind a distractor, v = %d" %
                                    (frame, a["ringsim_marker"]["label_index"], k, v))
            elif surely_free:
                free += 1
                if v != 2:
                    failures.append("frame %d marker %d keypoint %d: in the open, v = %d" %
                                    (frame, a["ringsim_marker"]["label_index"], k, v))
    print("keypoints: %d behind a distractor (v = 1 expected), %d in the open (v = 2 expected)" % (occluded, free))
    for f in failures[:50]:
        print("FAIL", f)
    print("%d failures" % len(failures))
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
