"""ringsim from Python: render scenes to numpy, detect markers, run sweeps, read datasets.

Built with the C++ tree into build/python/ringsim; use it with PYTHONPATH=build/python.
Conventions are ringsim's (docs/design.md): pixel centres at integer coordinates, camera
x right / y down / z forward, metres and radians, poses as {"rotation": 3x3 rows,
"translation_m": [x, y, z]} (cam_from_marker).

Bad input raises ringsim.Error (a ValueError) whose message is the command line's one line,
`file:key: what is wrong`.
"""

import inspect
import json
import os
import warnings

from . import _ringsim

Error = _ringsim.Error

__all__ = ["Error", "render", "detect", "sweep", "validate", "load_dataset", "detector_names"]

# configs/cameras of the source tree this module was built from: where {preset: NAME}
# cameras of scene dicts are found (a scene file finds its own, beside it).
from ._paths import PRESETS_DIR as _PRESETS_DIR


def _text_or_path(value, what):
    """(text, is_path) for a dict (serialised as JSON, which YAML reads) or a file path."""
    if isinstance(value, dict):
        return json.dumps(value), False
    if isinstance(value, (str, os.PathLike)):
        return os.fspath(value), True
    raise TypeError(f"{what}: expected a dict or a file path, got {type(value).__name__}")


def render(scene, seed=None):
    """Renders frame 0 of a scene; returns (image, label).

    scene: a dict with the keys of a scene file (camera, render, markers, ...) or the path of
    a scene YAML. seed: the sweep seed, as `ringsim render --seed`; None takes the scene's.
    The same scene and seed give the bytes `ringsim render` writes for frame 000000.
    image: a 2-D numpy array, uint8 or uint16 as the scene's bit depth. label: the frame
    label (schema ringsim.frame/1) as a dict.
    """
    text, is_path = _text_or_path(scene, "scene")
    presets = "" if is_path else _PRESETS_DIR
    image, label = _ringsim.render(text, is_path, -1 if seed is None else int(seed), presets)
    return image, json.loads(label)


def detect(image, camera, detector="ring", size_mm=90, preset=None, options=None):
    """Detects markers in a grey image; returns the list of detection dicts `ringsim detect` prints.

    image: any 2-D numpy array of uint8 or uint16 (16-bit is read as ringsim reads 16-bit PNGs).
    camera: a dict (a label's "camera" block) or a camera file (preset YAML, OpenCV or ROS
    calibration YAML, ROS 2 camera_info YAML, frame label JSON). detector: ring | ring_paper |
    apriltag | aruco | checkerboard (ring_paper: the ring detector with the paper's preset).
    size_mm: the marker size by its family's rule. preset: the ring detector's "paper" or
    "default" (None: default; detector="ring_paper" says the same). options: a dict of detector options or a --detector-config file.
    """
    camera_text, camera_is_path = _text_or_path(camera, "camera")
    if options is None:
        options_text, options_is_path = "", False
    else:
        options_text, options_is_path = _text_or_path(options, "options")
    out = _ringsim.detect(image, camera_text, camera_is_path, detector, float(size_mm),
                          preset or "default", options_text, options_is_path)
    return json.loads(out)


def sweep(config, out, threads=0, detectors=None):
    """Runs an experiment YAML into folder `out` (as `ringsim sweep`); returns summary.json as a dict.

    What `ringsim sweep` prints as warnings (an old detector spelling, a sweep axis that changes
    no image) is passed to warnings.warn, one call each.

    detectors: your own detectors, run after the experiment's: {"name": fn} or
    {"name": {"fn": fn, "family": "aruco"}} (see _user_detectors). An exception raised in fn
    stops the sweep with ringsim.Error naming the frame; the same call again resumes.
    """
    if detectors:
        summary, notes = _ringsim.sweep_with_detectors(os.fspath(config), os.fspath(out), int(threads),
                                                       _user_detectors(detectors))
    else:
        summary, notes = _ringsim.sweep(os.fspath(config), os.fspath(out), int(threads))
    for note in notes:
        warnings.warn(note, stacklevel=2)
    return json.loads(summary)


def load_dataset(directory):
    """A labelled dataset folder (NNNNNN.json + images) as a list of (image, label), in frame order."""
    frames = []
    for label_path in _ringsim.list_frame_labels(os.fspath(directory)):
        with open(label_path) as f:
            label = json.load(f)
        image_path = os.path.join(os.path.dirname(label_path), label["image"])
        frames.append((_ringsim.read_image(image_path), label))
    return frames


def detector_names():
    return list(_ringsim.detector_names())


# The keyword arguments a user's detector may take beyond (image, camera).
_DETECTOR_EXTRAS = ("size_m", "frame", "family")


def _user_detectors(detectors):
    """[(name, fn, family, extras, source)] of a {name: fn | {"fn": fn, "family": F}} dict.

    fn(image, camera) gets the frame's 8-bit grey image (a 2-D uint8 array) and the camera
    the built-ins are told (a dict as a label's "camera"), and returns a list of detection
    dicts as ringsim.detect returns them. It also gets those of size_m (the marker size told,
    metres), frame (the frame index) and family that its signature names (all of them with
    **kwargs). Without "family", a detector looks for the experiment's (or dataset's) only
    marker family.
    """
    if not isinstance(detectors, dict):
        raise TypeError(f"detectors: expected a dict {{name: fn}}, got {type(detectors).__name__}")
    out = []
    for name, value in detectors.items():
        family = ""
        fn = value
        if isinstance(value, dict):
            unknown = set(value) - {"fn", "family"}
            if unknown or "fn" not in value:
                raise Error(f"detectors.{name}: expected {{\"fn\": fn, \"family\": ...}}, got keys {sorted(value)}")
            fn, family = value["fn"], str(value.get("family", ""))
        if not callable(fn):
            raise Error(f"detectors.{name}: expected a callable fn(image, camera), got {type(fn).__name__}")
        try:
            parameters = inspect.signature(fn).parameters.values()
        except (TypeError, ValueError):
            parameters = []
        any_keyword = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in parameters)
        names = {p.name for p in parameters}
        extras = [e for e in _DETECTOR_EXTRAS if any_keyword or e in names]
        source = "python: " + getattr(fn, "__module__", "?") + "." + getattr(fn, "__qualname__", type(fn).__name__)
        out.append((str(name), fn, family, extras, source))
    return out


def validate(dataset, out, detectors, threads=0):
    """Validates a labelled dataset folder (as `ringsim validate`) into `out`; returns summary.json as a dict.

    detectors: built-in names ("aruco", "ring_paper", or a comma list), your own detectors as
    for sweep ({"name": fn} or {"name": {"fn": fn, "family": F}}), or a list mixing both.
    """
    names, user = [], {}
    entries = [detectors] if isinstance(detectors, (str, dict)) else list(detectors)
    for entry in entries:
        if isinstance(entry, str):
            names.extend(n.strip() for n in entry.split(",") if n.strip())
        elif isinstance(entry, dict):
            user.update(entry)
        else:
            raise TypeError(f"detectors: expected names or a dict of callables, got {type(entry).__name__}")
    summary = _ringsim.validate(os.fspath(dataset), os.fspath(out), names,
                                _user_detectors(user) if user else [], int(threads))
    return json.loads(summary)
