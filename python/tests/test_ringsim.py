"""The ringsim Python module against ground truth and independent code (pytest, run by ctest).

Every check is a round trip to something ringsim did not compute itself here: the label's
exact projections, an ArUco marker OpenCV drew, the PNG the command line writes.
"""

import json
import math
import os
import subprocess

import numpy as np
import pytest

import ringsim

SOURCE_DIR = os.environ.get("RINGSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("RINGSIM_BINARY", os.path.join(SOURCE_DIR, "build", "ringsim"))

CAMERA = {"width": 640, "height": 480, "fx": 1000, "fy": 1000, "cx": 319.5, "cy": 239.5,
          "distortion": [0, 0, 0, 0, 0]}


def ring_scene(bit_depth=8):
    # A ring 0.8 m away, tilted a little (rvec near (pi, 0, 0) faces the camera).
    return {
        "camera": CAMERA,
        "render": {"samples_per_pixel": 16, "bit_depth": bit_depth},
        "markers": [{"family": "ring", "id": 0, "size_mm": 90,
                     "cam_from_marker": {"rvec_rad": [math.pi + 0.15, 0.1, 0.2],
                                         "translation_m": [0.012, -0.007, 0.8]}}],
        "background": {"reflectance": 0.5},
        "seed": 3,
    }


def label_keypoints(label, marker=0):
    return {k["name"]: k["image_px"] for k in label["markers"][marker]["keypoints"]}


@pytest.mark.parametrize("bit_depth,dtype", [(8, np.uint8), (16, np.uint16)])
def test_render_dict_to_numpy_and_detect_ring_within_003_px(bit_depth, dtype):
    image, label = ringsim.render(ring_scene(bit_depth), seed=5)
    assert image.dtype == dtype and image.shape == (480, 640)
    assert label["schema"] == "ringsim.frame/1" and label["markers"][0]["family"] == "ring"
    detections = ringsim.detect(image, label["camera"], detector="ring", size_mm=90)
    assert len(detections) == 1 and detections[0]["id"] == 0
    truth = label_keypoints(label)
    for k in detections[0]["keypoints"]:
        if k["name"] in "ABCDE":
            error_px = math.dist(k["image_px"], truth[k["name"]])
            assert error_px < 0.03, (k["name"], error_px)
    t = detections[0]["cam_from_marker"]["translation_m"]
    assert math.dist(t, label["markers"][0]["cam_from_marker"]["translation_m"]) < 0.002


def test_render_matches_the_command_line_bytes(tmp_path):
    scene_path = tmp_path / "scene.yaml"
    scene_path.write_text(json.dumps(ring_scene()))  # JSON is YAML
    image, label = ringsim.render(str(scene_path), seed=11)
    subprocess.run([BINARY, "render", "--scene", str(scene_path), "--out", str(tmp_path / "out"),
                    "--seed", "11"], check=True, capture_output=True)
    (cli_image, cli_label), = ringsim.load_dataset(tmp_path / "out")
    assert np.array_equal(image, cli_image)
    assert label["seed"] == cli_label["seed"]
    assert label["markers"] == cli_label["markers"]


def test_aruco_found_in_an_image_opencv_drew():
    cv2 = pytest.importorskip("cv2")
    dictionary = cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50)
    side_px, x0, y0 = 180, 200, 150  # 6 modules of 30 px
    canvas = np.full((480, 640), 255, np.uint8)
    canvas[y0:y0 + side_px, x0:x0 + side_px] = cv2.aruco.drawMarker(dictionary, 3, side_px)
    detections = ringsim.detect(canvas, CAMERA, detector="aruco", size_mm=90)
    assert [d["id"] for d in detections] == [3]
    # Outer corners: pixel x0 covers [x0 - 0.5, x0 + 0.5] with integer pixel centres.
    left, top, right, bottom = x0 - 0.5, y0 - 0.5, x0 + side_px - 0.5, y0 + side_px - 0.5
    expected = {"top_left": (left, top), "top_right": (right, top),
                "bottom_right": (right, bottom), "bottom_left": (left, bottom)}
    corners = {k["name"]: k["image_px"] for k in detections[0]["keypoints"]}
    for name, xy in expected.items():
        assert math.dist(corners[name], xy) < 1.0, (name, corners[name], xy)
    # 90 mm over 180 px at fx = 1000 px: 0.5 m away.
    assert detections[0]["cam_from_marker"]["translation_m"][2] == pytest.approx(0.5, rel=0.02)


def test_bad_input_raises_error_with_the_one_line_message(tmp_path):
    scene = ring_scene()
    scene["markers"][0]["family"] = "hexagon"
    with pytest.raises(ringsim.Error) as info:
        ringsim.render(scene)
    message = str(info.value)
    assert "\n" not in message and "<scene>" in message and "family" in message
    assert isinstance(info.value, ValueError)

    missing = str(tmp_path / "no_such_scene.yaml")
    with pytest.raises(ringsim.Error, match="no_such_scene.yaml"):
        ringsim.render(missing)
    with pytest.raises(ringsim.Error, match="2-D"):
        ringsim.detect(np.zeros((480, 640, 3), np.uint8), CAMERA)
    with pytest.raises(ringsim.Error, match="uint8 or uint16"):
        ringsim.detect(np.zeros((480, 640), np.float32), CAMERA)
    with pytest.raises(ringsim.Error, match="camera is 640x480"):
        ringsim.detect(np.zeros((10, 10), np.uint8), CAMERA)
    with pytest.raises(ringsim.Error, match="unknown|detector"):
        ringsim.detect(np.zeros((480, 640), np.uint8), CAMERA, detector="qr")
    with pytest.raises(ringsim.Error, match="camera.fx"):
        ringsim.detect(np.zeros((480, 640), np.uint8), {k: v for k, v in CAMERA.items() if k != "fx"})


def test_sweep_and_load_dataset(tmp_path):
    config = tmp_path / "tiny.yaml"
    config.write_text(
        "name: tiny\n"
        f"scene: {os.path.join(SOURCE_DIR, 'configs', 'scenes', 'default.yaml')}\n"
        "markers: [{family: ring, size_mm: 90}]\n"
        "detectors: [ring]\n"
        "sweep: {distance_m: [1.0, 1.5]}\n"
        "frames_per_point: 1\nseed: 2\nsave_images: true\n")
    summary = ringsim.sweep(config, tmp_path / "out", threads=1)
    assert summary["schema"] == "ringsim.summary/1"
    assert summary["detectors"]["ring"]["overall"]["detection_rate"] == 1.0
    frames = ringsim.load_dataset(tmp_path / "out" / "images")
    assert len(frames) == 2
    for image, label in frames:
        assert image.shape == (label["camera"]["height"], label["camera"]["width"])
        assert label["markers"][0]["family"] == "ring"
    distances = sorted(f[1]["markers"][0]["cam_from_marker"]["translation_m"][2] for f in frames)
    assert distances == pytest.approx([1.0, 1.5], abs=1e-9)


def test_ring_paper_is_the_paper_preset_and_sweep_warnings_reach_python(tmp_path):
    # The command line's spelling: detector="ring_paper" is detector="ring", preset="paper".
    image, label = ringsim.render(ring_scene(), seed=5)
    by_name = ringsim.detect(image, label["camera"], detector="ring_paper", size_mm=90)
    by_preset = ringsim.detect(image, label["camera"], detector="ring", preset="paper", size_mm=90)
    default = ringsim.detect(image, label["camera"], detector="ring", size_mm=90)
    assert len(by_name) == 1
    assert by_name[0]["cam_from_marker"] == by_preset[0]["cam_from_marker"]
    assert by_name[0]["cam_from_marker"] != default[0]["cam_from_marker"]  # EPnP, not IPPE
    with pytest.raises(ringsim.Error, match="contradicts"):
        ringsim.detect(image, label["camera"], detector="ring_paper", preset="default_x")
    # An exposure axis on the ideal default scene changes no image: a Python warning.
    config = tmp_path / "idle.yaml"
    config.write_text(
        "name: idle\n"
        f"scene: {os.path.join(SOURCE_DIR, 'configs', 'scenes', 'default.yaml')}\n"
        "markers: [{family: ring, size_mm: 90}]\n"
        "detectors: [ring_paper]\n"
        "sweep: {distance_m: [1.0], exposure_us: [500, 1000]}\n")
    with pytest.warns(UserWarning, match="sweep.exposure_us: changes nothing"):
        summary = ringsim.sweep(config, tmp_path / "out", threads=1)
    assert list(summary["detectors"]) == ["ring_paper"]
