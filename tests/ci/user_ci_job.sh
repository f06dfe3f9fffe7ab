#!/usr/bin/env bash
# The CI job of docs/ci.md, step by step, as ctest runs it (test `user_ci_job`, label `ci`):
# install ringsim, render a dataset, run a user's detector over its images (here `ringsim
# detect` itself stands in for any program that writes ringsim detection lines), validate
# the detections, gate them. Then a seeded regression (the same detections with their
# keypoints moved by 1.5 px and their poses dropped) must fail the same gate, and the JUnit
# XML of both gates must parse.
#
#   bash tests/ci/user_ci_job.sh BUILD_DIR WORK_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
work=$2
rm -rf "$work"
mkdir -p "$work"
cd "$work"

# Step 1. Install ringsim (docs/ci.md builds it first; here the test's build tree is used).
cmake --install "$build" --prefix "$work/prefix" > install.log
ringsim=$work/prefix/bin/ringsim
"$ringsim" --help > /dev/null

# Step 2. Render a labelled dataset: one ArUco marker facing a 1280 x 1024 camera at 1.5 m.
cat > scene.yaml <<'YAML'
camera: {width: 1280, height: 1024, fx: 2000, fy: 2000, cx: 639.5, cy: 511.5, distortion: [0, 0, 0, 0, 0]}
render: {samples_per_pixel: 4}
markers:
  - family: aruco
    dictionary: DICT_4X4_50
    id: 7
    size_mm: 90
    cam_from_marker: {rvec_rad: [3.0, 0.2, 0.1], translation_m: [0.05, -0.03, 1.5]}
background: {reflectance: 0.5, distance_m: 2.0}
seed: 3
YAML
"$ringsim" render --scene scene.yaml --out dataset --frames 4

# Step 3. The user's detector writes one ringsim detection line per image.
for image in dataset/*.png; do
  "$ringsim" detect --detector aruco --camera "${image%.png}.json" "$image"
done > detections.jsonl

# Step 4. Validate the detections as the detector "my_detector".
"$ringsim" validate --dataset dataset --detections detections.jsonl --name my_detector --out results

# Step 5. Gate: exit 0 when every floor holds.
cat > floors.yaml <<'YAML'
floors:
  - {detector: my_detector, metric: detection_rate, min: 1.0}
  - {detector: my_detector, metric: keypoint_mean_px, max: 0.5}
  - {detector: my_detector, metric: translation_mean_mm, max: 5.0}
  - {detector: my_detector, metric: false_positives, max: 0}
YAML
"$ringsim" gate --summary results/summary.json --floors floors.yaml --junit results/gate.xml

# A seeded regression: every keypoint moved by 1.5 px in a seeded random direction, the poses
# dropped (ringsim poses the moved keypoints). The keypoint floor must fail: exit 1.
python3 - <<'PY'
import json, math, random
rng = random.Random(7)
with open("detections.jsonl") as f, open("regressed.jsonl", "w") as out:
    for line in f:
        j = json.loads(line)
        for d in j["detections"]:
            for k in d["keypoints"]:
                a = rng.uniform(0, 2 * math.pi)
                k["image_px"] = [k["image_px"][0] + 1.5 * math.cos(a), k["image_px"][1] + 1.5 * math.sin(a)]
            d["cam_from_marker"] = None
            d.pop("alternative_cam_from_marker", None)
            d.pop("alternative_reprojection_error_px", None)
        out.write(json.dumps(j) + "\n")
PY
"$ringsim" validate --dataset dataset --detections regressed.jsonl --name my_detector --out regressed
set +e
"$ringsim" gate --summary regressed/summary.json --floors floors.yaml --junit regressed/gate.xml > regressed/gate.txt
status=$?
set -e
cat regressed/gate.txt
if [ "$status" -ne 1 ]; then
  echo "user_ci_job: the regressed detections passed the gate (exit $status)" >&2
  exit 1
fi
grep -q "keypoint_mean_px.*FAIL" regressed/gate.txt

# Both JUnit files parse: four testcases each; no failure, then a failure on the keypoints
# (the pose posed from the moved points may fail its floor too).
python3 - <<'PY'
import xml.etree.ElementTree as ET
for path, regressed in (("results/gate.xml", False), ("regressed/gate.xml", True)):
    cases = ET.parse(path).getroot().findall("./testsuite/testcase")
    failed = [c.get("name") for c in cases if c.find("failure") is not None]
    assert len(cases) == 4, (path, len(cases))
    assert ("keypoint_mean_px overall" in failed) == regressed, (path, failed)
    assert regressed or not failed, (path, failed)
print("user_ci_job: passed")
PY
