#!/usr/bin/env python3
"""Writes the seed corpora of the fuzz harnesses (fuzz/README.md) into tests/fuzz/<harness>/.

Seeds are the project's own files (configs/, assets/) plus small images drawn here, each
prefixed by the selector byte its harness reads first. Run from anywhere; it rewrites only
the seed_* files it owns, so crash inputs saved beside them (crash_*) stay.
Python 3 standard library only (zlib for PNG)."""
import glob
import json
import os
import struct
import zlib

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
OUT = os.path.join(ROOT, "tests", "fuzz")


def put(harness, name, data):
    d = os.path.join(OUT, harness)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, "seed_" + name), "wb") as f:
        f.write(data)


def read(rel):
    with open(os.path.join(ROOT, rel), "rb") as f:
        return f.read()


def png(width, height, pixels, bit_depth=8, colour_type=0):
    """A PNG of rows `pixels` (bytes per row already packed)."""
    raw = b"".join(b"\0" + row for row in pixels)
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", width, height, bit_depth, colour_type, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b"")


def board(width, height, square):
    return [bytes(255 if ((x // square) + (y // square)) % 2 else 0 for x in range(width)) for y in range(height)]


def tag(width, height):
    """A black square with a white border and a few white cells: an ArUco/AprilTag look-alike."""
    rows = []
    for y in range(height):
        row = bytearray(255 for _ in range(width))
        for x in range(width):
            u, v = (x - width // 4) * 8 // (width // 2), (y - height // 4) * 8 // (height // 2)
            if 0 <= u < 8 and 0 <= v < 8:
                row[x] = 255 if (1 <= u < 7 and 1 <= v < 7 and (u * 3 + v * 5) % 4 == 0) else 0
        rows.append(bytes(row))
    return rows


# Scene YAML: every bundled scene.
for path in sorted(glob.glob(os.path.join(ROOT, "configs", "scenes", "*.yaml"))):
    put("scene_yaml", os.path.basename(path), read(path))

# Experiment YAML: the cheap ones to load (no arm trajectories of hundreds of poses).
for name in ["quickstart", "accuracy_ci", "sec5_1_tilt", "sec5_7_2_sizes", "sec5_7_1_resolution", "sec5_5_repeatability"]:
    put("experiment_yaml", name + ".yaml", read("configs/experiments/%s.yaml" % name))

# Detector configs: selector 0 apriltag, 1 aruco, 2 checkerboard, 3 ring.
selector = {"apriltag": 0, "aruco": 1, "checkerboard": 2, "ring": 3}
for path in sorted(glob.glob(os.path.join(ROOT, "configs", "detectors", "*.yaml"))):
    base = os.path.basename(path)
    which = next(v for k, v in selector.items() if base.startswith(k))
    put("detector_config", base, bytes([which]) + read(path))

# Camera files: selector 0 YAML (preset, OpenCV, ROS), 1 label via LoadCameraFile, 2 label via LoadFrameTruth.
for path in sorted(glob.glob(os.path.join(ROOT, "configs", "cameras", "*.yaml"))):
    put("camera_file", os.path.basename(path), b"\0" + read(path))
put("camera_file", "opencv.yaml", b"\0" + b"""%YAML:1.0
---
image_width: 640
image_height: 480
camera_matrix: !!opencv-matrix
   rows: 3
   cols: 3
   dt: d
   data: [ 536.07, 0., 342.37, 0., 536.01, 235.53, 0., 0., 1. ]
distortion_coefficients: !!opencv-matrix
   rows: 1
   cols: 5
   dt: d
   data: [ -0.265, -0.0467, 0.0018, -0.00031, 0.252 ]
""")
put("camera_file", "ros.yaml", b"\0" + b"""image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix: {rows: 3, cols: 3, data: [536.0, 0.0, 342.0, 0.0, 536.0, 235.0, 0.0, 0.0, 1.0]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [-0.27, 0.02, 0.0, 0.0, 0.0]}
""")
label = {
    "schema": "ringsim.frame/1", "image": "000000.png", "seed": 1,
    "camera": {"model": "opencv", "width": 640, "height": 480, "fx": 800.0, "fy": 800.0, "cx": 319.5,
               "cy": 239.5, "distortion": [0.01, 0, 0, 0, 0], "pixel_center": "integer"},
    "exposure_us": None,
    "markers": [{"family": "ring", "id": 3, "size_m": 0.09,
                 "cam_from_marker": {"rotation": [[1, 0, 0], [0, -1, 0], [0, 0, -1]], "translation_m": [0, 0, 2.0]},
                 "keypoints": [{"name": "center", "marker_m": [0, 0, 0], "image_px": [319.5, 239.5]}],
                 "visible_fraction": 1.0}],
}
text = json.dumps(label, indent=2).encode()
put("camera_file", "label_camera.json", b"\1" + text)
put("camera_file", "label_frame.json", b"\2" + text)
# seed_rendered_label_{camera,frame}.json (selectors 1 and 2) are the label of frame 0 of
# `ringsim render --scene configs/scenes/four_markers.yaml --frames 1`, kept as written.

# glTF: selector bit 0 set = .glb. The lab scene (embedded buffers and textures) and a quad
# whose buffer is the harness's buffer.bin (12 floats, 6 uint16 indices) with a ../ twin.
put("gltf", "lab_scene.gltf", b"\0" + read("assets/lab/lab_scene.gltf"))
quad = {
    "asset": {"version": "2.0"},
    "buffers": [{"byteLength": 60, "uri": "buffer.bin"}],
    "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 12}],
    "accessors": [{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
                  {"bufferView": 1, "componentType": 5123, "count": 6, "type": "SCALAR"}],
    "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
    "nodes": [{"name": "quad", "mesh": 0, "translation": [0, 0, 1]}],
    "scenes": [{"nodes": [0]}], "scene": 0,
}
put("gltf", "quad_buffer_bin.gltf", b"\0" + json.dumps(quad).encode())
quad["buffers"][0]["uri"] = "../gltf/buffer.bin"
put("gltf", "quad_dotdot.gltf", b"\0" + json.dumps(quad).encode())
quad["buffers"][0]["uri"] = "data:application/octet-stream;base64," + __import__("base64").b64encode(
    struct.pack("<12f", 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0) + struct.pack("<6H", 0, 1, 2, 1, 3, 2)).decode()
put("gltf", "quad_embedded.gltf", b"\0" + json.dumps(quad).encode())
quad["accessors"][0]["count"] = 6148914691236517206  # issue 16's crash
put("gltf", "issue16_count_wraps.gltf", b"\0" + json.dumps(quad).encode())

# Images: PNG 8-bit grey, 16-bit grey, RGB, palette-free; two small JPEGs from opencv-doc.
put("image_decode", "grey8.png", png(24, 16, board(24, 16, 4)))
put("image_decode", "grey16.png", png(12, 10, [b"".join(struct.pack(">H", (x * 5000 + y * 300) % 65536) for x in range(12)) for y in range(10)], bit_depth=16))
put("image_decode", "rgb.png", png(8, 8, [bytes((x * 30) % 256 for x in range(24)) for _ in range(8)], colour_type=2))
for name in ["blox.jpg", "LinuxLogo.jpg"]:
    path = "/usr/share/doc/opencv-doc/examples/data/" + name
    if os.path.exists(path):
        with open(path, "rb") as f:
            put("image_decode", name, f.read())

# Detectors on images: selector, width - 8, height - 8, pixels.
for which in range(4):
    w, h = 96, 80
    put("detectors_image", "board_%d" % which, bytes([which, w - 8, h - 8]) + b"".join(board(w, h, 12)))
    put("detectors_image", "tag_%d" % which, bytes([which, w - 8, h - 8]) + b"".join(tag(w, h)))

# frames.csv: the header (columns read from validate/frame_rows.cc) and two frames' rows.
import re
source = read("validate/frame_rows.cc").decode()
block = source[source.index("static const std::vector<std::string> columns = {"):]
block = block[:block.index("};")]
columns = re.findall(r'"([a-zA-Z0-9_]+)"', block)
def row(frame, detector, frame_rows):
    values = []
    for c in columns:
        values.append({"frame": str(frame), "detector": detector, "marker": "0", "family": "ring", "id": "3",
                       "group": "p0", "seed": "12345", "point": "0", "detected": "1", "wrong_id": "0",
                       "has_pose": "1", "false_positives": "0", "flip": "0", "has_arm": "0",
                       "frame_rows": str(frame_rows), "decoded_id": "3", "truth_qw": "1", "est_qw": "1", "arm_qw": "1"}.get(c, "0.25"))
    return ",".join(values) + "\n"
header = ",".join(columns) + "\n"
put("frames_csv", "two_frames.csv", (header + row(0, "ring", 2) + row(0, "aruco", 2) + row(1, "ring", 2) + row(1, "aruco", 2)).encode())
put("frames_csv", "cut_record.csv", (header + row(0, "ring", 2) + row(0, "aruco", 2) + row(1, "ring", 2)).encode())
put("frames_csv", "cut_line.csv", (header + row(0, "ring", 1))[:-40].encode())

# sweep.json and summary.json (selector 0 and 1), as a sweep and a merge write them; the
# summary is that of `ringsim validate` on the rendered frame above, when a build has left
# one in build/fuzz_seed_summary.json (kept as written otherwise).
manifest = {"schema": "ringsim.sweep/1",
            "fingerprint": {"experiment": "quickstart", "hash": "5f1d2c3b4a596877", "seed": 1, "frames": 48,
                            "overrides": ["--frames-per-point 1"]},
            "shard": "1/4", "planned_frames": 48}
put("sweep_files", "sweep.json", b"\0" + json.dumps(manifest, indent=2).encode())
manifest.update(shard="0/1", merged_from=["out/s0", "out/s1", "out/s2", "out/s3"])
put("sweep_files", "merged_sweep.json", b"\0" + json.dumps(manifest, indent=2).encode())
summary = os.path.join(ROOT, "build", "fuzz_seed_summary.json")
if os.path.exists(summary):
    with open(summary, "rb") as f:
        put("sweep_files", "summary.json", b"\1" + f.read())

# Detector options run on small images (selector as detector_config): the same files.
for path in sorted(glob.glob(os.path.join(OUT, "detector_config", "seed_*"))):
    with open(path, "rb") as f:
        put("detector_run", os.path.basename(path)[len("seed_"):], f.read())
