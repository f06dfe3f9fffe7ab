"""The module as a Python user meets it (pytest, run by ctest with test_ringsim.py).

Errors are ringsim.Error with the one short line; the Detector keeps its state and gives what
the one-off detect gives, from any strides or buffer; frame N, the EXR channels and the
exports are checked against the command line's own files, and the EXR's depth and marker
index against the label's exact ground truth.
"""

import functools
import inspect
import json
import math
import os
import subprocess

import numpy as np
import pytest

import ringsim

SOURCE_DIR = os.environ.get("RINGSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("RINGSIM_BINARY", os.path.join(SOURCE_DIR, "build", "ringsim"))

CAMERA = {"width": 320, "height": 240, "fx": 500, "fy": 500, "cx": 159.5, "cy": 119.5,
          "distortion": [0, 0, 0, 0, 0]}


def scene(seed=3):
    return {"camera": CAMERA, "render": {"samples_per_pixel": 4},
            "markers": [{"family": "ring", "id": 0, "size_mm": 90,
                         "cam_from_marker": {"rvec_deg": [188, 4, 2], "translation_m": [0.01, -0.01, 0.5]}}],
            "background": {"reflectance": 0.5}, "seed": seed}


@pytest.fixture(scope="module")
def frame():
    return ringsim.render(scene())


def short_error(excinfo, *parts):
    message = str(excinfo.value)
    assert "\n" not in message and len(message) < 200, message
    for part in parts:
        assert part in message, message
    return message


@pytest.mark.parametrize("bad", [None, [[0, 1], [2, 3]], "image.png", 3.5])
def test_a_non_array_image_is_a_short_ringsim_error(frame, bad):
    with pytest.raises(ringsim.Error) as excinfo:
        ringsim.detect(bad, frame[1]["camera"])
    short_error(excinfo, "image", type(bad).__name__)


def test_a_large_list_image_does_not_print_itself(frame):
    with pytest.raises(ringsim.Error) as excinfo:
        ringsim.detect(frame[0].tolist(), frame[1]["camera"])
    short_error(excinfo, "list")


def test_bad_arrays_are_refused_by_shape_and_dtype(frame):
    camera = frame[1]["camera"]
    huge = np.lib.stride_tricks.as_strided(np.zeros(1, np.uint8), shape=(2**32 + 240, 320), strides=(0, 0))
    with pytest.raises(ringsim.Error) as excinfo:
        ringsim.detect(huge, camera)
    short_error(excinfo, str(2**32 + 240))
    for bad in (frame[0].astype(np.float32), frame[0].astype(np.int16), frame[0][None]):
        with pytest.raises(ringsim.Error):
            ringsim.detect(bad, camera)


@pytest.mark.parametrize("seed", [-3, -1, True, 1.5])
def test_a_seed_must_be_a_whole_number_from_zero(seed):
    with pytest.raises(ringsim.Error) as excinfo:
        ringsim.render(scene(), seed=seed)
    short_error(excinfo, "seed")


def test_out_of_range_numbers_are_printed_short(frame):
    with pytest.raises(ringsim.Error) as excinfo:
        ringsim.detect(frame[0], frame[1]["camera"], size_mm=1e300)
    short_error(excinfo, "size_mm", "1e+300")
    camera = dict(frame[1]["camera"], fx=float("nan"))
    with pytest.raises(ringsim.Error) as excinfo:
        ringsim.detect(frame[0], camera)
    short_error(excinfo, "<camera>", "fx")


def test_dicts_are_held_to_the_json_budget_of_every_file(frame):
    deep = functools.reduce(lambda inner, _: [inner], range(100), [])
    camera = dict(frame[1]["camera"], extra=deep)
    with pytest.raises(ringsim.Error) as excinfo:
        ringsim.detect(frame[0], camera)
    short_error(excinfo, "<camera>", "nested deeper than 64 levels")
    with pytest.raises(ringsim.Error) as excinfo:
        ringsim.render(dict(scene(), extra=deep))
    short_error(excinfo, "<scene>", "nested deeper than 64 levels")


def test_version_is_the_command_line_version():
    out = subprocess.run([BINARY, "--version"], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["ringsim", ringsim.__version__]


def test_typed_package():
    package = os.path.dirname(ringsim.__file__)
    assert os.path.exists(os.path.join(package, "py.typed"))
    assert os.path.exists(os.path.join(package, "_ringsim.pyi"))
    for function in (ringsim.render, ringsim.detect, ringsim.load_dataset, ringsim.export, ringsim.Detector.detect):
        assert inspect.signature(function).return_annotation is not inspect.Signature.empty, function


def test_detector_keeps_giving_what_detect_gives_from_any_strides(frame):
    image, label = frame
    expected = ringsim.detect(image, label["camera"])
    assert len(expected) == 1

    def same(detections):
        assert len(detections) == 1
        for a, b in zip(detections[0]["keypoints"], expected[0]["keypoints"]):
            assert a["name"] == b["name"] and a["image_px"] == b["image_px"]

    detector = ringsim.Detector("ring", label["camera"])
    # Strided views: every other column of a doubled image, a flipped-twice view, a
    # Fortran-ordered copy, a memoryview (the buffer protocol without numpy), 16 bits.
    wide = np.repeat(image, 2, axis=1)
    for view in (image, wide[:, ::2], image[::-1][::-1], np.asfortranarray(image), memoryview(image),
                 image.astype(np.uint16) * 257, image):
        same(detector.detect(view))
    assert detector.detect(np.zeros((240, 320), np.uint8)) == []
    with pytest.raises(ringsim.Error):
        detector.detect(np.zeros((10, 10), np.uint8))  # not the camera's size


def test_render_returns_arrays_without_a_second_copy(frame):
    image = frame[0]
    assert not image.flags["OWNDATA"] and image.base is not None  # a view of the C++ buffer
    assert image.flags["C_CONTIGUOUS"] and image.shape == (240, 320)


def test_frame_n_is_the_command_lines_frame_n(tmp_path):
    scene_path = tmp_path / "scene.yaml"
    scene_path.write_text(json.dumps(scene()))
    subprocess.run([BINARY, "render", "--scene", str(scene_path), "--out", str(tmp_path / "out"), "--frames", "3",
                    "--seed", "9"], check=True, capture_output=True)
    frames = ringsim.load_dataset(tmp_path / "out")
    assert len(frames) == 3
    image, label = ringsim.render(str(scene_path), seed=9, frame=2)
    assert label["seed"] == frames[2][1]["seed"] and label["seed"] != frames[0][1]["seed"]
    assert np.array_equal(image, frames[2][0])


def test_exr_channels_hold_the_labels_ground_truth():
    image, label, channels = ringsim.render(scene(), exr=True)
    for name in ("Y", "Z", "marker_index", "marker_id", "u", "v"):
        assert channels[name].shape == image.shape, name
    marker = label["markers"][0]
    # At the marker centre F the pixel-centre ray hits the marker at its depth.
    f = next(k for k in marker["keypoints"] if k["name"] == "F")
    x, y = (int(round(c)) for c in f["image_px"])
    assert channels["marker_index"][y, x] == 0 and channels["marker_id"][y, x] == 0
    assert abs(channels["Z"][y, x] - marker["cam_from_marker"]["translation_m"][2]) < 0.01
    assert channels["marker_index"][0, 0] == -1 and math.isnan(channels["u"][0, 0])


def test_load_dataset_reads_labels_through_the_checked_reader(tmp_path):
    scene_path = tmp_path / "scene.yaml"
    scene_path.write_text(json.dumps(scene()))
    subprocess.run([BINARY, "render", "--scene", str(scene_path), "--out", str(tmp_path / "d")], check=True,
                   capture_output=True)
    label_path = tmp_path / "d" / "000000.json"
    label = json.loads(label_path.read_text())
    del label["image"]
    label_path.write_text(json.dumps(label))
    with pytest.raises(ringsim.Error) as excinfo:
        ringsim.load_dataset(tmp_path / "d")
    short_error(excinfo, "000000.json", "image")


def test_export_writes_what_the_command_line_writes(tmp_path):
    scene_path = tmp_path / "scene.yaml"
    scene_path.write_text(json.dumps(scene()))
    subprocess.run([BINARY, "render", "--scene", str(scene_path), "--out", str(tmp_path / "d"), "--frames", "2",
                    "--exr"], check=True, capture_output=True)
    counts = ringsim.export(tmp_path / "d", tmp_path / "py", format="coco")
    subprocess.run([BINARY, "export", "--format", "coco", "--dataset", str(tmp_path / "d"), "--out",
                    str(tmp_path / "cli")], check=True, capture_output=True)
    assert (tmp_path / "py" / "annotations.json").read_bytes() == (tmp_path / "cli" / "annotations.json").read_bytes()
    assert counts["images"] == 2 and counts["annotations"] == 2
    assert ringsim.export(tmp_path / "d", tmp_path / "bop")["images"] == 2
    with pytest.raises(ringsim.Error):
        ringsim.export(tmp_path / "d", tmp_path / "x", format="voc")
