#!/usr/bin/env python3
"""An ArUco detector for ringsim, written from OpenCV's documentation, not from ringsim's code.

Sources: OpenCV 4.6 "Detection of ArUco Markers" (cv2.aruco.Dictionary_get,
cv2.aruco.DetectorParameters_create, cv2.aruco.detectMarkers, cornerRefinementMethod) and
cv::solvePnP with SOLVEPNP_IPPE_SQUARE, whose documentation fixes the corner order of the
square: (-L/2, L/2, 0), (L/2, L/2, 0), (L/2, -L/2, 0), (-L/2, -L/2, 0), the order in which
detectMarkers returns the corners (clockwise from the top-left as printed).

ringsim's side is only its documented schema (docs/design.md): a detection is
{"family", "id", "keypoints": [{"name", "image_px"}], "cam_from_marker": {"rotation",
"translation_m"}, "reprojection_error_px"}; a square tag's keypoints are named top_left,
top_right, bottom_right, bottom_left and center; pixel centres are integers (OpenCV's own
convention, so no shift); the marker frame is x right, y up, z toward the viewer (the frame of
the object points above); the camera is {"fx", "fy", "cx", "cy", "distortion": [k1, k2, p1,
p2, k3]}.

Three ways to run it:
  * from Python:  ringsim.sweep(config, out, detectors={"mine": detector.detect})
  * as a command: detectors: [{name: mine, command: [python3, detector.py, --serve], family: aruco}]
  * on files:     python3 detector.py [--camera FILE] [--size-mm 90] IMAGE|DIR ...
    prints one ringsim detection line per image ({"image", "detector", "detections",
    "time_ms"}, as `ringsim detect` prints them).
"""

import argparse
import glob
import json
import os
import sys
import time

import cv2
import numpy as np

DEFAULT_DICTIONARY = "DICT_4X4_50"
CORNER_NAMES = ("top_left", "top_right", "bottom_right", "bottom_left")


def _aruco(dictionary_name):
    dictionary = cv2.aruco.Dictionary_get(getattr(cv2.aruco, dictionary_name))
    parameters = cv2.aruco.DetectorParameters_create()
    # Sub-pixel corners (the tutorial's cornerRefinementMethod); the default NONE leaves
    # the corners of the polygon approximation, to the pixel.
    parameters.cornerRefinementMethod = cv2.aruco.CORNER_REFINE_SUBPIX
    return dictionary, parameters


def _camera_matrix(camera):
    k = np.array([[camera["fx"], 0, camera["cx"]], [0, camera["fy"], camera["cy"]], [0, 0, 1]], dtype=np.float64)
    return k, np.array(camera.get("distortion", [0, 0, 0, 0, 0]), dtype=np.float64)


def _diagonal_crossing(c):
    """Where the diagonals top_left-bottom_right and top_right-bottom_left cross: the image of
    the square's centre under a pinhole camera (a projective map keeps the crossing)."""
    p, r = c[0], c[2] - c[0]
    q, s = c[1], c[3] - c[1]
    denominator = r[0] * s[1] - r[1] * s[0]
    if abs(denominator) < 1e-12:
        return c.mean(axis=0)
    t = ((q[0] - p[0]) * s[1] - (q[1] - p[1]) * s[0]) / denominator
    return p + t * r


def detect(image, camera, size_m=None, dictionary=DEFAULT_DICTIONARY):
    """Detections of `dictionary`'s markers in a 2-D uint8 image, as ringsim's detection dicts.

    camera: ringsim's camera dict. size_m: the marker's black border, metres; with it each
    detection carries the pose from cv2.solvePnP (IPPE_SQUARE), without it only the
    keypoints (ringsim then poses them).
    """
    grey = np.ascontiguousarray(image, dtype=np.uint8)
    aruco_dictionary, parameters = _aruco(dictionary)
    corners, ids, _ = cv2.aruco.detectMarkers(grey, aruco_dictionary, parameters=parameters)
    if ids is None:
        return []
    k, distortion = _camera_matrix(camera)
    detections = []
    for marker_corners, marker_id in zip(corners, ids.ravel()):
        c = marker_corners.reshape(4, 2).astype(np.float64)
        centre = _diagonal_crossing(c)
        keypoints = [{"name": n, "image_px": [float(x), float(y)]} for n, (x, y) in zip(CORNER_NAMES, c)]
        keypoints.append({"name": "center", "image_px": [float(centre[0]), float(centre[1])]})
        detection = {"family": "aruco", "id": int(marker_id), "keypoints": keypoints,
                     "center_px": [float(centre[0]), float(centre[1])]}
        if size_m is not None:
            h = size_m / 2
            square = np.array([[-h, h, 0], [h, h, 0], [h, -h, 0], [-h, -h, 0]], dtype=np.float64)
            ok, rvec, tvec = cv2.solvePnP(square, c, k, distortion, flags=cv2.SOLVEPNP_IPPE_SQUARE)
            if ok:
                rotation, _ = cv2.Rodrigues(rvec)
                projected, _ = cv2.projectPoints(square, rvec, tvec, k, distortion)
                error_px = float(np.mean(np.linalg.norm(projected.reshape(4, 2) - c, axis=1)))
                detection["cam_from_marker"] = {"rotation": rotation.tolist(),
                                                "translation_m": tvec.ravel().tolist()}
                detection["reprojection_error_px"] = error_px
        detections.append(detection)
    return detections


def serve(dictionary):
    """ringsim's command protocol: one request line in, one reply line out, until stdin ends."""
    for line in sys.stdin:
        if not line.strip():
            continue
        try:
            request = json.loads(line)
            image = cv2.imread(request["image"], cv2.IMREAD_GRAYSCALE)
            if image is None:
                raise ValueError("cannot read " + request["image"])
            reply = {"detections": detect(image, request["camera"], request["size_m"], dictionary)}
        except Exception as error:  # the reply names it; ringsim stops the sweep with it
            reply = {"error": f"{type(error).__name__}: {error}"}
        sys.stdout.write(json.dumps(reply) + "\n")
        sys.stdout.flush()


def _label_beside(image_path):
    """The ringsim label NNNNNN.json beside NNNNNN.png, or None."""
    path = os.path.splitext(image_path)[0] + ".json"
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def detect_files(paths, camera_file, size_mm, dictionary, name):
    camera = None
    if camera_file:
        with open(camera_file) as f:
            camera = json.load(f)
        camera = camera.get("camera", camera)  # a ringsim label or a bare camera dict
    images = []
    for path in paths:
        images.extend(sorted(glob.glob(os.path.join(path, "*.png"))) if os.path.isdir(path) else [path])
    for path in images:
        label = _label_beside(path)
        frame_camera = camera or (label or {}).get("camera")
        if frame_camera is None:
            raise SystemExit(f"{path}: no --camera and no label beside it")
        size_m = size_mm / 1000 if size_mm else None
        if size_m is None and label:
            sizes = [m["size_m"] for m in label.get("markers", []) if m.get("family") == "aruco"]
            size_m = sizes[0] if sizes else None
        image = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        if image is None:
            raise SystemExit(f"{path}: cannot read the image")
        start = time.perf_counter()
        detections = detect(image, frame_camera, size_m if size_m else 0.09, dictionary)
        time_ms = (time.perf_counter() - start) * 1e3
        print(json.dumps({"image": path, "detector": name, "detections": detections, "time_ms": time_ms}))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--serve", action="store_true", help="speak ringsim's command protocol on stdin/stdout")
    parser.add_argument("--dictionary", default=DEFAULT_DICTIONARY, help="a cv2.aruco DICT_* name")
    parser.add_argument("--camera", help="a ringsim label or camera JSON (default: the label beside each image)")
    parser.add_argument("--size-mm", type=float, help="marker size (default: the label's, else 90)")
    parser.add_argument("--name", default="opencv_aruco", help="the lines' detector name")
    parser.add_argument("images", nargs="*", help="images or folders of *.png")
    args = parser.parse_args()
    if not hasattr(cv2.aruco, args.dictionary):
        parser.error(f"--dictionary: unknown {args.dictionary}")
    if args.serve:
        serve(args.dictionary)
    else:
        if not args.images:
            parser.error("give --serve or images")
        detect_files(args.images, args.camera, args.size_mm, args.dictionary, args.name)


if __name__ == "__main__":
    main()
