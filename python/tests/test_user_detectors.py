"""A user's detector in a sweep, three ways: the example detector of examples/opencv_aruco
(written from OpenCV's documentation, not ringsim's code) as a Python callable, as a command
speaking ringsim's line protocol, and as a program writing ringsim detection lines.

The callable and the command run the same function on the same 8-bit images, so their
frames.csv rows must be identical apart from the time; both must agree with the built-in
aruco detector (the same cv2.aruco corners, another pose solver) within the known
differences stated at each check.
"""

import csv
import functools
import importlib.util
import json
import math
import os
import subprocess
import sys
import threading

import pytest

import ringsim

SOURCE_DIR = os.environ.get("RINGSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("RINGSIM_BINARY", os.path.join(SOURCE_DIR, "build", "ringsim"))
EXAMPLE = os.path.join(SOURCE_DIR, "examples", "opencv_aruco", "detector.py")
FRAMES = 24

cv2 = pytest.importorskip("cv2")


def load_example():
    spec = importlib.util.spec_from_file_location("opencv_aruco_example", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


example = load_example()


def write_experiment(folder, detectors, save_images):
    """aruco_24.yaml with its scene made absolute, `detectors` replaced (JSON is YAML)."""
    with open(os.path.join(SOURCE_DIR, "tests", "user_detector", "aruco_24.yaml")) as f:
        text = f.read()
    scene = os.path.join(SOURCE_DIR, "tests", "user_detector", "scene.yaml")
    text = text.replace("scene: scene.yaml", "scene: " + json.dumps(scene))
    text = text.replace("detectors: [aruco]", "detectors: " + json.dumps(detectors))
    text += f"save_images: {'true' if save_images else 'false'}\n"
    path = os.path.join(folder, "experiment.yaml")
    with open(path, "w") as f:
        f.write(text)
    return path


def command_entry(name="cmd", timeout_s=120):
    # sys.executable: the interpreter running these tests has cv2 (Debian's python3-opencv).
    return {"name": name, "command": [sys.executable, EXAMPLE, "--serve"], "family": "aruco",
            "timeout_s": timeout_s}


def read_rows(out):
    with open(os.path.join(out, "frames.csv")) as f:
        return list(csv.DictReader(f))


def by_detector(rows, detector):
    return {int(r["frame"]): r for r in rows if r["detector"] == detector}


ERROR_COLUMNS = ["detected", "wrong_id", "has_pose", "false_positives", "flip",
                 "est_tx_m", "est_ty_m", "est_tz_m", "est_qw", "est_qx", "est_qy", "est_qz",
                 "err_tx_mm", "err_ty_mm", "err_tz_mm", "err_t_mm",
                 "err_rx_deg", "err_ry_deg", "err_rz_deg", "err_r_deg",
                 "keypoint_err_px", "reprojection_px", "decoded_id"]


@pytest.fixture(scope="module")
def sweep_out(tmp_path_factory):
    """One 24-frame sweep with the built-in aruco, the command and the callable, threads=2."""
    folder = tmp_path_factory.mktemp("user_sweep")
    config = write_experiment(str(folder), ["aruco", command_entry()], save_images=True)
    out = str(folder / "out")
    idents = set()

    def py(image, camera, size_m):
        idents.add(threading.get_ident())
        return example.detect(image, camera, size_m)

    summary = ringsim.sweep(config, out, threads=2, detectors={"py": {"fn": py, "family": "aruco"}})
    return out, summary, idents


def test_callable_and_command_give_identical_rows_on_24_frames(sweep_out):
    out, summary, _ = sweep_out
    rows = read_rows(out)
    py, cmd = by_detector(rows, "py"), by_detector(rows, "cmd")
    assert sorted(py) == sorted(cmd) == list(range(FRAMES))
    for frame in range(FRAMES):
        for column in ERROR_COLUMNS:
            assert py[frame][column] == cmd[frame][column], (frame, column)
    assert sum(int(r["detected"]) for r in py.values()) == FRAMES
    # Each is a detector like any other in the summary.
    assert {"aruco", "py", "cmd"} <= set(summary["detectors"])


def test_callable_runs_on_the_worker_threads(sweep_out):
    # threads=2: fn is called from both workers (the GIL is taken only around the call).
    assert len(sweep_out[2]) == 2


def test_example_agrees_with_builtin_aruco_within_known_differences(sweep_out):
    out, _, _ = sweep_out
    rows = read_rows(out)
    builtin, mine = by_detector(rows, "aruco"), by_detector(rows, "py")
    for frame in range(FRAMES):
        b, m = builtin[frame], mine[frame]
        # The same cv2.aruco.detectMarkers with the same parameters (SUBPIX): the same markers.
        assert (b["detected"], b["decoded_id"], b["false_positives"]) == (m["detected"], m["decoded_id"],
                                                                          m["false_positives"]), frame
        # Known difference 1, the centre keypoint: the built-in projects the marker centre
        # through its pose, the example takes the crossing of the diagonals, which is exact
        # without distortion; the scene's k1 = -0.05 moves it by a fraction of the barrel
        # shift at the marker. The four corners are the same, so the mean over five points
        # differs by at most a fifth of the centre's difference: 0.05 px.
        assert abs(float(b["keypoint_err_px"]) - float(m["keypoint_err_px"])) < 0.05, frame
        # Known difference 2, the pose: the built-in refines IPPE_SQUARE with Levenberg-
        # Marquardt on the corners' reprojection error, the example keeps cv2.solvePnP's
        # IPPE_SQUARE. Both fit the same four corners, so the two translations differ by less
        # than either's error from the truth plus 1 mm of solver difference.
        dt = math.dist([float(b[k]) for k in ("est_tx_m", "est_ty_m", "est_tz_m")],
                       [float(m[k]) for k in ("est_tx_m", "est_ty_m", "est_tz_m")]) * 1e3
        assert dt < max(float(b["err_t_mm"]), float(m["err_t_mm"])) + 1.0, (frame, dt)
        # The rotation: turned 25 deg or more, perspective fixes it and the two solvers agree
        # within 0.25 deg; facing the camera (yaw 0) four corners hardly constrain the tilt
        # (the planar pose's two-fold ambiguity), so the unrefined IPPE rotation may be a few
        # degrees off where LM's is not: there both stay below the flip threshold (30 deg) and
        # within 5 deg of each other.
        dr = abs(float(b["err_r_deg"]) - float(m["err_r_deg"]))
        if float(b["yaw_deg"]) >= 25:
            assert dr < 0.25, (frame, dr)
        else:
            assert dr < 5 and b["flip"] == m["flip"] == "0", (frame, dr)


def test_validate_with_a_callable_scores_the_saved_dataset_as_the_sweep(sweep_out, tmp_path):
    out, _, _ = sweep_out
    summary = ringsim.validate(os.path.join(out, "images"), str(tmp_path / "val"),
                               detectors=["aruco", {"py": lambda image, camera, size_m: example.detect(image, camera, size_m)}])
    assert {"aruco", "py"} <= set(summary["detectors"])
    sweep_rows, val_rows = read_rows(out), read_rows(str(tmp_path / "val"))
    for detector in ("aruco", "py"):
        s, v = by_detector(sweep_rows, detector), by_detector(val_rows, detector)
        assert sorted(v) == list(range(FRAMES))
        for frame in range(FRAMES):
            for column in ("detected", "err_t_mm", "err_r_deg", "keypoint_err_px"):
                assert s[frame][column] == v[frame][column], (detector, frame, column)


def test_files_mode_writes_ringsim_detection_lines(sweep_out):
    out, _, _ = sweep_out
    images = os.path.join(out, "images")
    lines = subprocess.run([sys.executable, EXAMPLE, images], check=True, capture_output=True,
                           text=True).stdout.splitlines()
    pngs = sorted(f for f in os.listdir(images) if f.endswith(".png"))
    assert len(lines) == len(pngs) == FRAMES
    # The line's keys and the detections' keys are those `ringsim detect` prints.
    first = os.path.join(images, pngs[0])
    reference = json.loads(subprocess.run([BINARY, "detect", "--detector", "aruco", "--camera",
                                           os.path.splitext(first)[0] + ".json", first],
                                          check=True, capture_output=True, text=True).stdout.splitlines()[0])
    for line, png in zip(lines, pngs):
        record = json.loads(line)
        assert {"image", "detector", "detections", "time_ms"} <= set(record) <= set(reference)
        assert record["image"] == os.path.join(images, png)
        for d in record["detections"]:
            assert set(d) <= set(reference["detections"][0])
        # The same function as the callable on the same file: the same detections.
        with open(os.path.join(images, os.path.splitext(png)[0] + ".json")) as f:
            label = json.load(f)
        image = cv2.imread(os.path.join(images, png), cv2.IMREAD_GRAYSCALE)
        assert record["detections"] == json.loads(json.dumps(
            example.detect(image, label["camera"], label["markers"][0]["size_m"])))


class Flaky:
    """A detector that raises from frame 10 on while `fail` is set."""

    def __init__(self):
        self.fail = True

    def __call__(self, image, camera, size_m, frame):
        if self.fail and frame >= 10:
            raise ValueError(f"no luck at frame {frame}")
        return example.detect(image, camera, size_m)


def test_exception_in_fn_stops_the_sweep_and_the_same_call_resumes(tmp_path):
    config = write_experiment(str(tmp_path), ["aruco"], save_images=False)
    out = str(tmp_path / "out")
    flaky = Flaky()
    with pytest.raises(ringsim.Error) as raised:
        ringsim.sweep(config, out, threads=2, detectors={"mine": flaky})
    message = str(raised.value)
    assert message.startswith("detectors.mine: frame ") and "python detector 'mine' raised ValueError: no luck at frame" in message
    assert "\n" not in message
    with open(os.path.join(out, "frames.csv")) as f:
        before = f.read().splitlines()
    done = {int(line.split(",")[0]) for line in before[1:]}
    assert done and max(done) >= 0 and len(done) < FRAMES
    flaky.fail = False
    ringsim.sweep(config, out, threads=2, detectors={"mine": flaky})
    with open(os.path.join(out, "frames.csv")) as f:
        after = f.read().splitlines()
    # The finished frames are kept as they were and none is done twice.
    assert set(before) <= set(after)
    rows = read_rows(out)
    for detector in ("aruco", "mine"):
        assert sorted(by_detector(rows, detector)) == list(range(FRAMES))
    assert len(rows) == 2 * FRAMES
    # Another callable under the same name is another sweep: the folder is not resumed.
    with pytest.raises(ringsim.Error, match="fingerprint"):
        ringsim.sweep(config, out, threads=2, detectors={"mine": example.detect})


@pytest.mark.parametrize("result,expected", [
    ([{"family": "aruco", "id": 3, "keypoints": [{"name": "top_left", "image_px": [float("nan"), 1.0]}]}],
     "returned what is no list of detection dicts (ValueError: Out of range float values"),
    ([{"family": "aruco", "id": 3, "keypionts": [{"name": "top_left", "image_px": [1.0, 1.0]}]}],
     "returned an invalid detection: detections[0].keypionts: unknown key"),
    ({"family": "aruco"}, "expected a list of detection dicts"),
    ([{"family": "ring", "id": 0, "keypoints": [{"name": "A", "image_px": [1.0, 1.0]}]}], "family 'ring'"),
    # Held to the depth budget of every JSON ringsim reads before it is parsed.
    (functools.reduce(lambda inner, _: [inner], range(100), []), "returned what is nested deeper than 64 levels"),
])
def test_bad_returns_stop_the_sweep_naming_the_frame(tmp_path, result, expected):
    config = write_experiment(str(tmp_path), ["aruco"], save_images=False)
    with pytest.raises(ringsim.Error) as raised:
        ringsim.sweep(config, str(tmp_path / "out"), threads=2, detectors={"bad": lambda image, camera: result})
    assert "detectors.bad: frame " in str(raised.value) and expected in str(raised.value), str(raised.value)


def test_bad_detector_entries_are_refused_before_any_frame(tmp_path):
    config = write_experiment(str(tmp_path), ["aruco"], save_images=False)
    out = str(tmp_path / "out")
    with pytest.raises(ringsim.Error, match="built-in detector's name"):
        ringsim.sweep(config, out, detectors={"aruco": example.detect})
    with pytest.raises(ringsim.Error, match="expected a callable"):
        ringsim.sweep(config, out, detectors={"mine": 3})
    with pytest.raises(ringsim.Error, match=r"\[a-z0-9_\]\+"):
        ringsim.sweep(config, out, detectors={"My Detector": example.detect})
    assert not os.path.exists(os.path.join(out, "frames.csv"))


def test_command_line_sweep_with_a_dying_command_exits_2_with_one_line(tmp_path):
    # The command's script path is relative: the command runs in the experiment's folder.
    (tmp_path / "dies.py").write_text("import sys\nsys.stdin.readline()\nprint('model missing', file=sys.stderr)\nsys.exit(5)\n")
    entry = {"name": "dies", "command": [sys.executable, "dies.py"], "family": "aruco", "timeout_s": 60}
    config = write_experiment(str(tmp_path), [entry], save_images=False)
    result = subprocess.run([BINARY, "sweep", "--config", config, "--out", str(tmp_path / "out")],
                            capture_output=True, text=True, timeout=300)
    assert result.returncode == 2
    lines = [l for l in result.stderr.splitlines() if "error" in l]
    assert len(lines) == 1, result.stderr
    assert config + ":detectors[0]: frame " in lines[0] and f"command '{sys.executable} dies.py'" in lines[0]
    assert "exited with status 5" in lines[0] and "model missing" in lines[0], lines[0]


def test_a_detections_file_gives_the_callables_rows(sweep_out, tmp_path):
    # The third way in: the example's files mode writes ringsim detection lines for the saved
    # images, and `ringsim validate --detections` scores them. The same function on the same
    # 8-bit images as the callable, read back through the one detection reader: the same
    # per-frame errors as the sweep's callable, to the last digit of frames.csv.
    out, _, _ = sweep_out
    images = os.path.join(out, "images")
    detections = tmp_path / "example.jsonl"
    with open(detections, "w") as f:
        subprocess.run([sys.executable, EXAMPLE, images], check=True, stdout=f)
    val = str(tmp_path / "val")
    subprocess.run([BINARY, "validate", "--dataset", images, "--detections", str(detections),
                    "--name", "file", "--out", val], check=True, capture_output=True, text=True)
    swept, scored = by_detector(read_rows(out), "py"), by_detector(read_rows(val), "file")
    assert sorted(scored) == list(range(FRAMES))
    for frame in range(FRAMES):
        for column in ERROR_COLUMNS:
            assert swept[frame][column] == scored[frame][column], (frame, column)
    # The same file through ringsim.validate(detections=...) gives the same rows.
    summary = ringsim.validate(images, str(tmp_path / "val_py"), detections={"file": str(detections)})
    assert summary["detectors"]["file"]["source"].startswith("file: ")
    by_py = by_detector(read_rows(str(tmp_path / "val_py")), "file")
    for frame in range(FRAMES):
        for column in ERROR_COLUMNS:
            assert by_py[frame][column] == scored[frame][column], (frame, column)


def test_validate_refuses_a_bad_detections_entry(sweep_out, tmp_path):
    out, _, _ = sweep_out
    with pytest.raises(ringsim.Error, match="detections.mine: expected a file path"):
        ringsim.validate(os.path.join(out, "images"), str(tmp_path / "v"), detections={"mine": {"path": "x"}})
    assert not os.path.exists(tmp_path / "v")
