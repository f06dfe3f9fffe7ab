"""ringsim.render on a scene with `randomize:` draws frame N's scene as `ringsim render
--frames N` does: the same pixels, the same poses and the same recorded draws."""

import json
import os
import subprocess

import numpy as np

import ringsim

SOURCE_DIR = os.environ.get("RINGSIM_SOURCE_DIR", os.path.join(os.path.dirname(__file__), "..", ".."))
BINARY = os.environ.get("RINGSIM_BINARY", os.path.join(SOURCE_DIR, "build", "ringsim"))


def random_scene():
    return {
        "camera": {"width": 320, "height": 240, "fx": 400, "fy": 400, "cx": 159.5, "cy": 119.5},
        "render": {"samples_per_pixel": 1},
        "markers": [{"family": "ring", "id": 2, "size_mm": 90},
                    {"family": "aruco", "id": 3, "size_mm": 60}],
        "light": {"illuminance_lux": 800},
        "exposure_us": 1000,
        "seed": 5,
        "randomize": {"markers_per_frame": [1, 2],
                      "pose": {"distance_m": [0.7, 2.0], "tilt_deg": [0, 50]},
                      "exposure_us": {"log_uniform": [300, 3000]}},
    }


def test_render_draws_each_frame_as_the_command_line(tmp_path):
    scene_path = tmp_path / "scene.yaml"
    scene_path.write_text(json.dumps(random_scene()))  # JSON is YAML
    frames = 3
    subprocess.run([BINARY, "render", "--scene", str(scene_path), "--out", str(tmp_path / "out"),
                    "--frames", str(frames)], check=True, capture_output=True)
    cli = ringsim.load_dataset(tmp_path / "out")
    assert len(cli) == frames
    poses = set()
    for frame, (cli_image, cli_label) in enumerate(cli):
        image, label = ringsim.render(random_scene(), frame=frame)
        assert np.array_equal(image, cli_image), frame
        assert label["randomize"] == cli_label["randomize"], frame
        assert label["markers"] == cli_label["markers"], frame
        poses.update(json.dumps(m["cam_from_marker"]) for m in label["markers"])
    assert len(poses) >= frames  # a new scene each frame
