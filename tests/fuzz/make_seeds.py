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
put("camera_file", "ros2.yaml", b"\0" + b"""header:
  stamp: {sec: 0, nanosec: 0}
  frame_id: camera
height: 480
width: 640
distortion_model: plumb_bob
d: [-0.27, 0.02, 0.0, 0.0, 0.0]
k: [536.0, 0.0, 342.0, 0.0, 536.0, 235.0, 0.0, 0.0, 1.0]
r: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
p: [536.0, 0.0, 342.0, 0.0, 0.0, 536.0, 235.0, 0.0, 0.0, 0.0, 1.0, 0.0]
binning_x: 0
binning_y: 0
roi: {x_offset: 0, y_offset: 0, height: 0, width: 0, do_rectify: false}
""")
# Selector 3: ringsim camera models (`ringsim camera fit`'s output).
for path in sorted(glob.glob(os.path.join(ROOT, "configs", "camera_models", "*.yaml"))):
    put("camera_file", "model_" + os.path.basename(path), b"\3" + read(path))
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
quad["accessors"][0]["count"] = 6148914691236517206  # an element count whose byte size wraps (a crash of the first fuzz round)
put("gltf", "accessor_count_wraps.gltf", b"\0" + json.dumps(quad).encode())

# Textured quads: the harness's image.png by uri, the same PNG embedded as a data uri, and
# as a bufferView of an embedded buffer (the three ways glTF carries an image).
quad["accessors"][0]["count"] = 4
quad["buffers"][0]["uri"] = "buffer.bin"
quad["accessors"].append({"bufferView": 2, "componentType": 5126, "count": 4, "type": "VEC2"})
quad["bufferViews"].append({"buffer": 0, "byteOffset": 0, "byteLength": 32})
quad["meshes"][0]["primitives"][0]["attributes"]["TEXCOORD_0"] = 2
quad["meshes"][0]["primitives"][0]["material"] = 0
quad["materials"] = [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}, "baseColorFactor": [1, 1, 1, 1]}}]
quad["textures"] = [{"source": 0, "sampler": 0}]
quad["samplers"] = [{"magFilter": 9728, "minFilter": 9728}]
quad["images"] = [{"uri": "image.png"}]
put("gltf", "quad_texture_uri.gltf", b"\0" + json.dumps(quad).encode())
rgba = png(2, 2, [bytes([255, 0, 0, 255, 0, 255, 0, 255]), bytes([0, 0, 255, 255, 255, 255, 255, 255])], colour_type=6)
quad["images"] = [{"uri": "data:image/png;base64," + __import__("base64").b64encode(rgba).decode()}]
put("gltf", "quad_texture_data_uri.gltf", b"\0" + json.dumps(quad).encode())
geometry = struct.pack("<12f", 0, 0, 0, 1, 0, 0, 0, 1, 0, 1, 1, 0) + struct.pack("<6H", 0, 1, 2, 1, 3, 2)
padded = rgba + b"\0" * (-len(rgba) % 4)
quad["buffers"] = [{"byteLength": len(geometry) + len(padded),
                    "uri": "data:application/octet-stream;base64," + __import__("base64").b64encode(geometry + padded).decode()}]
quad["bufferViews"].append({"buffer": 0, "byteOffset": len(geometry), "byteLength": len(rgba)})
quad["images"] = [{"bufferView": 3, "mimeType": "image/png"}]
put("gltf", "quad_texture_buffer_view.gltf", b"\0" + json.dumps(quad).encode())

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
# A sharded sweep's summary.json (tests/slurm_array_test.sh leaves them in the build folder).
summary = os.path.join(ROOT, "build", "slurm_array_test", "run1", "shard_1", "summary.json")
if os.path.exists(summary):
    with open(summary) as f:
        put("sweep_files", "shard_summary.json", b"\1" + json.dumps(json.load(f), separators=(",", ":")).encode())
summary = os.path.join(ROOT, "build", "fuzz_seed_summary.json")
if os.path.exists(summary):
    with open(summary, "rb") as f:
        put("sweep_files", "summary.json", b"\1" + f.read())

# Every option of each detector written out (the defaults each reader documents), so the
# fuzzer mutates values of keys it would rarely spell by chance.
all_options = {
    "apriltag": (0, """detector: apriltag
tag_family: tag36h11
quad_decimate: 2.0
quad_sigma: 0.0
refine_edges: true
nthreads: 1
decode_sharpening: 0.25
max_hamming: 2
max_decode_table_mb: 1024
min_decision_margin: 0
min_cluster_pixels: 5
max_nmaxima: 10
critical_angle_deg: 10
max_line_fit_mse: 10.0
min_white_black_diff: 5
deglitch: false
estimate_pose: true
pose_method: ippe_lm
"""),
    "aruco": (1, """detector: aruco
dictionary: DICT_4X4_50
adaptive_thresh_win_size_min: 3
adaptive_thresh_win_size_max: 23
adaptive_thresh_win_size_step: 10
adaptive_thresh_constant: 7
min_marker_perimeter_rate: 0.03
max_marker_perimeter_rate: 4.0
polygonal_approx_accuracy_rate: 0.03
min_corner_distance_rate: 0.05
min_distance_to_border: 3
min_marker_distance_rate: 0.05
corner_refinement: SUBPIX
corner_refinement_win_size: 5
corner_refinement_max_iterations: 30
corner_refinement_min_accuracy: 0.1
marker_border_bits: 1
perspective_remove_pixel_per_cell: 4
perspective_remove_ignored_margin_per_cell: 0.13
max_erroneous_bits_in_border_rate: 0.35
min_otsu_std_dev: 5.0
error_correction_rate: 0.6
april_tag_quad_decimate: 0.0
april_tag_quad_sigma: 0.0
april_tag_min_cluster_pixels: 5
april_tag_max_nmaxima: 10
april_tag_critical_rad: 0.1745
april_tag_max_line_fit_mse: 10.0
april_tag_min_white_black_diff: 5
april_tag_deglitch: 0
detect_inverted_marker: false
use_aruco3_detection: false
min_side_length_canonical_img: 32
min_marker_length_ratio_original_img: 0.0
estimate_pose: true
pose_method: ippe_lm
"""),
    "checkerboard": (2, """detector: checkerboard
inner_corners: [9, 6]
square_mm: 25
method: classic
adaptive_thresh: true
normalize_image: true
filter_quads: false
fast_check: false
sb_exhaustive: false
sb_accuracy: false
max_boards: 1
max_image_pixels: 16777216
time_budget_ms: 10000
search_max_side_px: 0
subpix_half_window_px: 5
subpix_max_iterations: 30
subpix_epsilon_px: 0.01
estimate_pose: true
pose_method: ippe_lm
"""),
    "ring": (3, """detector: ring
blur_kernel_px: 3
blur_sigma_px: 0.8
canny_low: 40
canny_high: 100
h_min: 1.3
h_max: 2.3
k: 0.1
max_line_distance_px: 1.13
max_cross_ratio_error: 0.33
max_t_error: 0.006
code_book_size: 17
candidate_t_error: 0.03
"""),
}
for name, (which, text) in all_options.items():
    put("detector_config", name + "_all_options.yaml", bytes([which]) + text.encode())

# Detector options run on small images (selector as detector_config): the same files.
for path in sorted(glob.glob(os.path.join(OUT, "detector_config", "seed_*"))):
    with open(path, "rb") as f:
        put("detector_run", os.path.basename(path)[len("seed_"):], f.read())
