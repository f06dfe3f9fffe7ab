"""ringsim from Python: render scenes to numpy, detect markers, run sweeps, read and export datasets.

Built with the C++ tree into build/python/ringsim (use it with PYTHONPATH=build/python), or
installed by `cmake --install` into PREFIX/lib/python3.X/site-packages. Conventions are
ringsim's (docs/design.md): pixel centres at integer coordinates, camera x right / y down /
z forward, metres and radians, poses as {"rotation": 3x3 rows, "translation_m": [x, y, z]}
(cam_from_marker).

Bad input raises ringsim.Error (a ValueError) whose message is the command line's one line,
`file:key: what is wrong`.
"""

from __future__ import annotations

import inspect
import json
import math
import operator
import os
import warnings
from typing import Any, Dict, List, Mapping, Optional, Tuple, Union

import numpy as np

from . import _ringsim

Error = _ringsim.Error
__version__: str = _ringsim.__version__

__all__ = ["Error", "Detector", "render", "detect", "sweep", "validate", "load_dataset", "export",
           "detector_names", "__version__"]

# Where {preset: NAME} cameras of scene dicts are found (a scene file finds its own, beside
# it): the source tree's configs/cameras in the build tree, PREFIX/share/ringsim installed.
from ._paths import DATA_DIR as _DATA_DIR, PRESETS_DIR as _PRESETS_DIR

if _DATA_DIR:
    _ringsim.set_data_dir(_DATA_DIR)

PathLike = Union[str, "os.PathLike[str]"]
Label = Dict[str, Any]
DetectionList = List[Dict[str, Any]]


def _first_non_finite(value: Any, path: str = "") -> Optional[str]:
    """The key path of the first NaN or infinity in a dict/list, None when there is none."""
    if isinstance(value, float) and not math.isfinite(value):
        return path
    if isinstance(value, Mapping):
        for k, v in value.items():
            found = _first_non_finite(v, f"{path}.{k}" if path else str(k))
            if found is not None:
                return found
    elif isinstance(value, (list, tuple)):
        for i, v in enumerate(value):
            found = _first_non_finite(v, f"{path}[{i}]")
            if found is not None:
                return found
    return None


def _text_or_path(value: Any, what: str) -> Tuple[str, bool]:
    """(text, is_path) for a dict (serialised as JSON, which YAML reads) or a file path."""
    if isinstance(value, Mapping):
        bad = _first_non_finite(value)
        if bad is not None:
            raise Error(f"<{what}>:{bad}: must be a finite number")
        return json.dumps(value), False
    if isinstance(value, (str, os.PathLike)):
        return os.fspath(value), True
    raise Error(f"{what}: expected a dict or a file path, got {type(value).__name__}")


def _whole_number(value: Any, what: str, low: int, high: int) -> int:
    """`value` as an int in [low, high]; ringsim.Error otherwise (bools and floats too)."""
    if isinstance(value, bool):
        raise Error(f"{what}: expected a whole number, got {value!r}")
    try:
        number = operator.index(value)
    except TypeError:
        raise Error(f"{what}: expected a whole number, got {type(value).__name__}") from None
    if not low <= number <= high:
        raise Error(f"{what}: must be in [{low}, {high}], got {number}")
    return number


def _number(value: Any, what: str) -> float:
    try:
        return float(value)
    except (TypeError, ValueError):
        raise Error(f"{what}: expected a number, got {type(value).__name__}") from None


def render(scene: Union[Mapping[str, Any], PathLike], seed: Optional[int] = None, frame: int = 0,
           exr: bool = False) -> Union[Tuple[np.ndarray, Label], Tuple[np.ndarray, Label, Dict[str, np.ndarray]]]:
    """Renders frame `frame` of a scene; returns (image, label), or (image, label, channels) with exr=True.

    scene: a dict with the keys of a scene file (camera, render, markers, ...) or the path of
    a scene YAML. seed: the sweep seed, as `ringsim render --seed` (>= 0); None takes the
    scene's. frame: the frame index (its seed is DeriveSeed(seed, frame)), so the same scene,
    seed and frame give the bytes `ringsim render --frames N` writes for that frame.
    image: a 2-D numpy array, uint8 or uint16 as the scene's bit depth. label: the frame
    label (schema ringsim.frame/1) as a dict. channels (exr=True): the EXR's channels as 2-D
    arrays (Y, Z, marker_index, marker_id, u, v, and E_lux, electrons with physics).
    """
    text, is_path = _text_or_path(scene, "scene")
    presets = "" if is_path else _PRESETS_DIR
    seed_value = -1 if seed is None else _whole_number(seed, "seed", 0, 2**63 - 1)
    frame_value = _whole_number(frame, "frame", 0, 999999)
    out = _ringsim.render(text, is_path, seed_value, presets, frame_value, bool(exr))
    if exr:
        image, label, channels = out
        return image, json.loads(label), dict(channels)
    image, label = out
    return image, json.loads(label)


class Detector:
    """One detector with its camera, built once and kept: its buffers are reused across calls.

    name: ring | ring_paper | apriltag | aruco | checkerboard (as `--detector` spells it).
    camera: a dict (a label's "camera" block) or a camera file (preset YAML, OpenCV or ROS
    calibration YAML, ROS 2 camera_info YAML, frame label JSON). options: a dict of detector
    options or a --detector-config file. size_mm: the marker size by its family's rule.
    preset: the ring detector's "paper" or "default" (None: default).
    """

    def __init__(self, name: str, camera: Union[Mapping[str, Any], PathLike],
                 options: Union[Mapping[str, Any], PathLike, None] = None, size_mm: float = 90,
                 preset: Optional[str] = None) -> None:
        camera_text, camera_is_path = _text_or_path(camera, "camera")
        if options is None:
            options_text, options_is_path = "", False
        else:
            options_text, options_is_path = _text_or_path(options, "options")
        if not isinstance(name, str):
            raise Error(f"detector: expected a name, got {type(name).__name__}")
        self.name = name
        self._detector = _ringsim.Detector(camera_text, camera_is_path, name, _number(size_mm, "size_mm"),
                                           preset or "default", options_text, options_is_path)

    def detect(self, image: np.ndarray) -> DetectionList:
        """The detections of one 2-D uint8 or uint16 image (any strides), as `ringsim detect` prints them."""
        return json.loads(self._detector.detect(image))

    def __repr__(self) -> str:
        return f"ringsim.Detector({self.name!r})"


def detect(image: np.ndarray, camera: Union[Mapping[str, Any], PathLike], detector: str = "ring",
           size_mm: float = 90, preset: Optional[str] = None,
           options: Union[Mapping[str, Any], PathLike, None] = None) -> DetectionList:
    """Detects markers in a grey image; returns the list of detection dicts `ringsim detect` prints.

    A one-off Detector(detector, camera, options, size_mm, preset).detect(image); keep a
    Detector to run many images. image: any 2-D numpy array of uint8 or uint16 (16-bit is
    read as ringsim reads 16-bit PNGs). size_mm is not read from a label.
    """
    return Detector(detector, camera, options=options, size_mm=size_mm, preset=preset).detect(image)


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


def load_dataset(directory: PathLike) -> List[Tuple[np.ndarray, Label]]:
    """A labelled dataset folder (NNNNNN.json + images) as a list of (image, label), in frame order.

    Each label is read by the C++ label reader (every key checked, as `ringsim validate` reads
    it); the images are as stored (uint8 or uint16).
    """
    frames = []
    for label_path in _ringsim.list_frame_labels(os.fspath(directory)):
        image, label = _ringsim.load_dataset_frame(label_path)
        frames.append((image, json.loads(label)))
    return frames


def export(dataset: PathLike, out: PathLike, format: str = "bop", split: str = "test",
           scene_id: int = 0) -> Dict[str, int]:
    """Exports a labelled dataset rendered with exr=True / `--exr` as `ringsim export --format bop|coco`.

    Returns the counts the command prints (images, annotations, and objects or categories).
    split and scene_id are BOP's (ignored for COCO).
    """
    return dict(_ringsim.export(str(format), os.fspath(dataset), os.fspath(out), str(split),
                                _whole_number(scene_id, "scene_id", 0, 999999)))


def detector_names() -> List[str]:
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


def validate(dataset, out, detectors=None, threads=0, detections=None):
    """Validates a labelled dataset folder (as `ringsim validate`) into `out`; returns summary.json as a dict.

    detectors: built-in names ("aruco", "ring_paper", or a comma list), your own detectors as
    for sweep ({"name": fn} or {"name": {"fn": fn, "family": F}}), or a list mixing both.
    detections: detections another program wrote, scored as `ringsim validate --detections`:
    {"name": FILE} or {"name": {"file": FILE, "format": "ringsim"|"bop"|"coco", "family": F,
    "export": EXPORT_DIR}} (format, family and export optional, as on the command line).
    """
    names, user = [], {}
    entries = [] if detectors is None else [detectors] if isinstance(detectors, (str, dict)) else list(detectors)
    for entry in entries:
        if isinstance(entry, str):
            names.extend(n.strip() for n in entry.split(",") if n.strip())
        elif isinstance(entry, dict):
            user.update(entry)
        else:
            raise TypeError(f"detectors: expected names or a dict of callables, got {type(entry).__name__}")
    files = []
    for name, spec in (detections or {}).items():
        if isinstance(spec, (str, os.PathLike)):
            spec = {"file": spec}
        if not isinstance(spec, dict) or "file" not in spec or set(spec) - {"file", "format", "family", "export"}:
            raise Error(f"detections.{name}: expected a file path or {{file, format, family, export}}")
        files.append((str(name), os.fspath(spec["file"]), str(spec.get("format", "")), str(spec.get("family", "")),
                      os.fspath(spec.get("export", ""))))
    summary = _ringsim.validate(os.fspath(dataset), os.fspath(out), names,
                                _user_detectors(user) if user else [], files, int(threads))
    return json.loads(summary)
