#!/usr/bin/env python3
"""Time and corner accuracy of checkerboard search methods on rendered frames (the checkerboard search-time study of docs/decisions.md).

For every frame (a label JSON beside its image, as `ringsim sweep` writes with
`save_images: true`) and every detector config (a checkerboard options YAML), one
`ringsim detect` process; its CPU time (user + sys of the child, start-up included), whether
it found the board, and the found corners against the label's true corners (mean and max
distance, px). A process that exceeds --cpu-limit-s is stopped by RLIMIT_CPU and reported as
"> limit". Prints one markdown table row per (frame, config).

  python3 bench/checkerboard_methods.py --ringsim build/ringsim --cpu-limit-s 300 \
      --config classic.yaml fast.yaml ... -- FRAME.json ...
"""
import argparse
import json
import math
import os
import resource
import signal
import subprocess
import sys


def truth_corners(label):
    for m in label["markers"]:
        if m["family"] == "checkerboard":
            return m.get("distance_m"), {k["name"]: k["image_px"] for k in m["keypoints"]}, m
    raise SystemExit("no checkerboard in the label")


def run(ringsim, config, label_path, cpu_limit_s):
    image = label_path[:-len(".json")] + ".png"
    def limit():
        resource.setrlimit(resource.RLIMIT_CPU, (cpu_limit_s, cpu_limit_s + 5))
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run([ringsim, "detect", "--detector", "checkerboard", "--detector-config", config,
                        "--camera", label_path, image], capture_output=True, text=True, preexec_fn=limit)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if p.returncode < 0 and -p.returncode in (signal.SIGXCPU, signal.SIGKILL):
        return cpu, None, True
    if p.returncode != 0:
        raise SystemExit(f"ringsim detect failed ({p.returncode}): {p.stderr.strip()}")
    line = json.loads(p.stdout.splitlines()[0])
    return cpu, line, False


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--ringsim", default="build/ringsim")
    ap.add_argument("--config", nargs="+", required=True)
    ap.add_argument("--cpu-limit-s", type=int, default=300)
    ap.add_argument("frames", nargs="+")
    a = ap.parse_args()
    print("| frame | distance m | square px | config | CPU s | found | corner err mean px | max px |")
    print("|---|---|---|---|---|---|---|---|")
    for frame in a.frames:
        label = json.load(open(frame))
        _, truth, marker = truth_corners(label)
        t = marker["cam_from_marker"]["translation_m"]
        distance = math.sqrt(sum(x * x for x in t))
        c0, c1 = truth["corner_0_0"], truth["corner_0_1"]
        square_px = math.hypot(c0[0] - c1[0], c0[1] - c1[1])
        for config in a.config:
            cpu, line, killed = run(a.ringsim, config, frame, a.cpu_limit_s)
            name = os.path.basename(config)
            if killed:
                print(f"| {os.path.basename(frame)} | {distance:.2f} | {square_px:.1f} | {name} | > {a.cpu_limit_s} "
                      f"(stopped at {cpu:.1f}) | - | - | - |")
                sys.stdout.flush()
                continue
            dets = [d for d in line["detections"] if d["family"] == "checkerboard"]
            if not dets:
                print(f"| {os.path.basename(frame)} | {distance:.2f} | {square_px:.1f} | {name} | {cpu:.2f} | no | - | - |")
                sys.stdout.flush()
                continue
            errors = []
            for k in dets[0]["keypoints"]:
                if k["name"] in truth:
                    x, y = k["image_px"]
                    tx, ty = truth[k["name"]]
                    errors.append(math.hypot(x - tx, y - ty))
            mean = sum(errors) / len(errors)
            print(f"| {os.path.basename(frame)} | {distance:.2f} | {square_px:.1f} | {name} | {cpu:.2f} | yes"
                  f"{' (over budget)' if line.get('over_budget') else ''} | {mean:.4f} | {max(errors):.4f} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
