#!/usr/bin/env python3
"""Cost of the Python binding: a loop of Detector.detect calls against `ringsim bench` on the
same 640 x 480 frame, in one run, as a ratio of CPU time per call.

The frame is rendered by the module (ringsim.render) and saved as a PNG, which
`ringsim bench --images` times in its own child processes: each child makes --warmup
untimed calls and then one timed call, and reports that call's CPU time (the detector's
thread; OpenCV limited to one thread, cv::setNumThreads(1)). The Python side makes the same
calls through one ringsim.Detector (buffers kept), each timed by the process's CPU clock
(every thread, so OpenCV threads the module might start count too), including the array's
copy in, the detections' JSON out and json.loads. Both report the median per call; the
ratio is python / bench.

Usage (Debian's python3, which has numpy; the module from the build folder):
  PYTHONPATH=build/python /usr/bin/python3 bench/python_detect_loop.py \
      --ringsim build/ringsim [--calls 1000] [--detector ring] [--children 10]
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import ringsim

SOURCE_DIR = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def render_frame(folder):
    """A 640 x 480 frame of all four markers 2 m away (configs/scenes/four_markers.yaml at the
    640 x 480 preset), saved as frame.png; returns (image, camera dict, png path)."""
    scene = os.path.join(folder, "scene.yaml")
    with open(os.path.join(SOURCE_DIR, "configs", "scenes", "four_markers.yaml")) as f:
        text = f.read()
    preset = os.path.join(SOURCE_DIR, "configs", "cameras", "jhsm130bs_640x480.yaml")
    text = text.replace("preset: jhsm130bs_1280x1024", "preset: " + preset)
    with open(scene, "w") as f:
        f.write(text)
    image, label = ringsim.render(scene)
    png = os.path.join(folder, "frame.png")
    import cv2  # Debian's python3-opencv, only to write the PNG the bench reads
    cv2.imwrite(png, image)
    return image, label["camera"], png


def python_calls(detector, image, calls):
    """CPU ms of each of `calls` calls of detector.detect(image), and their wall ms in all."""
    cpu = []
    wall_start = time.perf_counter()
    for _ in range(calls):
        t0 = time.process_time_ns()
        detector.detect(image)
        cpu.append((time.process_time_ns() - t0) * 1e-6)
    return cpu, (time.perf_counter() - wall_start) * 1e3


def bench_calls(ringsim_binary, png, camera_file, detector, children, warmup):
    """CPU ms of the timed call of each of `children` bench children on the frame."""
    # One copy of the frame per child: the bench times each file once.
    copies = []
    for k in range(children):
        copy = png[:-len(".png")] + "_%d_%d.png" % (len(os.listdir(os.path.dirname(png))), k)
        os.link(png, copy)
        copies.append(copy)
    cmd = [ringsim_binary, "bench", "--json", "--detector", detector, "--camera", camera_file,
           "--warmup", str(warmup), "--images"] + copies
    out = subprocess.run(cmd, capture_output=True, text=True, check=True).stdout
    doc = json.loads(out)
    times = []
    for image in doc["images"]:
        times.append(image["results"][detector]["cpu_ms"])
    return times


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--ringsim", default=os.path.join(SOURCE_DIR, "build", "ringsim"))
    parser.add_argument("--calls", type=int, default=1000, help="timed Python calls")
    parser.add_argument("--detector", default="ring")
    parser.add_argument("--children", type=int, default=10, help="rounds: Python calls, then one bench child with one timed call")
    parser.add_argument("--warmup", type=int, default=100, help="untimed calls in each bench child")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        image, camera, png = render_frame(folder)
        camera_file = os.path.join(folder, "camera.json")
        with open(camera_file, "w") as f:
            json.dump({"schema": "ringsim.frame/1", "image": "frame.png", "camera": camera, "markers": []}, f)
        # Interleaved in rounds (Python calls, then one bench child), so that both see the
        # same load on a shared machine.
        d = ringsim.Detector(args.detector, camera)
        found = d.detect(image)
        for _ in range(10):
            d.detect(image)
        python_cpu, python_wall, bench = [], 0.0, []
        for round_index in range(args.children):
            calls = args.calls // args.children + (1 if round_index < args.calls % args.children else 0)
            cpu, wall = python_calls(d, image, calls)
            python_cpu += cpu
            python_wall += wall
            bench += bench_calls(args.ringsim, png, camera_file, args.detector, 1, args.warmup)
    median_py, mean_py, wall_py = statistics.median(python_cpu), statistics.fmean(python_cpu), python_wall / len(python_cpu)
    median_bench = statistics.median(bench)
    print(f"frame: 640 x 480, four markers; detector {args.detector}; {len(found)} detections per call")
    print(f"python  Detector.detect: {len(python_cpu)} calls, CPU ms per call median {median_py:.3f}, "
          f"mean {mean_py:.3f}; wall {wall_py:.3f} ms per call")
    print(f"ringsim bench --images: {len(bench)} children x ({args.warmup} warm-up + 1 timed) calls, "
          f"CPU ms of the timed call median {median_bench:.3f} (min {min(bench):.3f}, max {max(bench):.3f})")
    print(f"ratio python / bench (medians): {median_py / median_bench:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
