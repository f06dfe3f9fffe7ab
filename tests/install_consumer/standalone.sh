#!/usr/bin/env bash
# The installed ringsim alone (tests/install_consumer/run.cmake, step 3): run from a scratch
# folder with the source tree hidden (HIDDEN, when given, must then be empty).
# usage: standalone.sh PREFIX WORK PYTHON PYTHON_SITE VERSION [HIDDEN]
set -euo pipefail
prefix=$1 work=$2 python=$3 site=$4 version=$5 hidden=${6:-}
if [ -n "$hidden" ] && [ -n "$(ls -A "$hidden")" ]; then
  echo "standalone: $hidden is not hidden" >&2
  exit 1
fi
mkdir -p "$work/run" && cd "$work/run"
test "$("$prefix/bin/ringsim" --version)" = "ringsim $version"
# A scene outside any configs/ folder: its camera preset comes from share/ringsim.
cat > scene.yaml <<'YAML'
camera: {preset: jhsm130bs_1280x1024}
render: {samples_per_pixel: 4}
markers:
  - {family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_deg: [185, 3, 0], translation_m: [0.02, 0, 1.2]}}
background: {reflectance: 0.5}
seed: 5
YAML
"$prefix/bin/ringsim" render --scene scene.yaml --out frames > /dev/null
test -s frames/000000.png && test -s frames/000000.json
grep -q '"width": 1280' frames/000000.json || grep -q '"width":1280' frames/000000.json
"$work/build/render_detect_score" scene.yaml
# A user's experiment on an installed example scene (its preset inside share/ringsim); the
# sweep ends by printing the report's answer.
cat > experiment.yaml <<YAML
name: standalone
scene: $prefix/share/ringsim/configs/experiments/scenes/jhsm_1280.yaml
markers: [{family: ring, id: 0, size_mm: 90}]
detectors: [ring]
sweep: {distance_m: [1.0, 1.5]}
frames_per_point: 1
seed: 1
YAML
"$prefix/bin/ringsim" sweep --config experiment.yaml --out sweep --progress none 2> sweep.log || { cat sweep.log; exit 1; }
grep -q "Answer:" sweep.log || { cat sweep.log; exit 1; }
test -s sweep/report.html
if [ -n "$site" ]; then
  env -i PATH=/usr/bin:/bin HOME="$work" PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$prefix/$site" "$python" - "$prefix" "$version" <<'PY'
import sys
import ringsim
prefix, version = sys.argv[1:3]
assert ringsim.__file__.startswith(prefix), ringsim.__file__
assert ringsim.__version__ == version, ringsim.__version__
scene = {"camera": {"preset": "jhsm130bs_640x480"}, "render": {"samples_per_pixel": 4},
         "markers": [{"family": "ring", "id": 0, "size_mm": 90,
                      "cam_from_marker": {"rvec_deg": [185, 3, 0], "translation_m": [0.01, 0, 0.8]}}],
         "seed": 2}
image, label = ringsim.render(scene)
assert image.shape == (480, 640), image.shape
detections = ringsim.Detector("ring", label["camera"]).detect(image)
assert len(detections) == 1 and detections[0]["id"] == 0, detections
print("standalone: python", ringsim.__version__, "from", ringsim.__file__)
PY
fi
echo "standalone: ringsim $version ran from $prefix alone"
