#!/usr/bin/python3
"""CPU time of one OpenCV checkerboard search call on rendered frames (the checkerboard search-time study of docs/decisions.md).

Debian's python3-opencv is the OpenCV ringsim links (4.6), so a call here is the call the
checkerboard detector makes. Each (image, variant) runs in its own child process with one
OpenCV thread and RLIMIT_CPU = --cpu-limit-s; the child's CPU time is reported, "> limit"
when the limit stopped it. Variants:
  classic        findChessboardCorners(ADAPTIVE_THRESH | NORMALIZE_IMAGE), the paper's search
  classic_fast   the same with CALIB_CB_FAST_CHECK
  classic_S      classic on a copy shrunk (INTER_AREA) to longer side S (search_max_side_px)
  sb             findChessboardCornersSB(NORMALIZE_IMAGE | ACCURACY)
  sb_S           sb on the shrunk copy
Usage: /usr/bin/python3 bench/checkerboard_calls.py --pattern 6x5 --cpu-limit-s 60 \
          --variant classic classic_1024 sb -- IMAGE.png ...
"""
import argparse
import os
import resource
import sys


def child(image_path, variant, pattern, limit_s):
    resource.setrlimit(resource.RLIMIT_CPU, (limit_s, limit_s + 5))
    import cv2
    cv2.setNumThreads(1)
    grey = cv2.imread(image_path, cv2.IMREAD_GRAYSCALE)
    name = variant
    side = None
    if "_" in variant and variant.rsplit("_", 1)[1].isdigit():
        name, side = variant.rsplit("_", 1)[0], int(variant.rsplit("_", 1)[1])
    if side and max(grey.shape) > side:
        f = side / max(grey.shape)
        grey = cv2.resize(grey, None, fx=f, fy=f, interpolation=cv2.INTER_AREA)
    if name in ("classic", "classic_fast"):
        flags = cv2.CALIB_CB_ADAPTIVE_THRESH | cv2.CALIB_CB_NORMALIZE_IMAGE
        if name == "classic_fast":
            flags |= cv2.CALIB_CB_FAST_CHECK
        ok, _ = cv2.findChessboardCorners(grey, pattern, flags=flags)
    elif name == "sb":
        ok, _ = cv2.findChessboardCornersSB(grey, pattern, flags=cv2.CALIB_CB_NORMALIZE_IMAGE | cv2.CALIB_CB_ACCURACY)
    else:
        raise SystemExit("unknown variant " + variant)
    os._exit(0 if ok else 3)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--pattern", default="6x5", help="inner corners, cols x rows")
    ap.add_argument("--cpu-limit-s", type=int, default=60)
    ap.add_argument("--variant", nargs="+", required=True)
    ap.add_argument("images", nargs="+")
    a = ap.parse_args()
    pattern = tuple(int(x) for x in a.pattern.split("x"))
    print("| image | variant | CPU s | found |")
    print("|---|---|---|---|")
    for image in a.images:
        for variant in a.variant:
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            pid = os.fork()
            if pid == 0:
                child(image, variant, pattern, a.cpu_limit_s)
            _, status = os.waitpid(pid, 0)
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
            if os.WIFSIGNALED(status):
                result, found = f"> {a.cpu_limit_s} (stopped at {cpu:.1f})", "-"
            else:
                result, found = f"{cpu:.2f}", "yes" if os.WEXITSTATUS(status) == 0 else "no"
            print(f"| {os.path.basename(image)} | {variant} | {result} | {found} |")
            sys.stdout.flush()


if __name__ == "__main__":
    main()
