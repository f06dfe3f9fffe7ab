#!/usr/bin/env python3
"""The "Absolute errors: ideal / lab" tables of docs/results/lab/README.md, from two runs'
summary.json.

    python3 docs/results/lab/absolute_errors.py IDEAL_DIR LAB_DIR EXPERIMENT...
    e.g. docs/results docs/results/lab sec5_1_h_exposure sec5_3_exposure

For each experiment and detector: frames found (detected / frames), the mean translation and
rotation error against the true pose, and against the arm-reported pose (the commanded pose
with the lab's hand-eye error; "-" where a run has none), ideal / **lab**, 3 significant
digits. Nothing else is computed.
"""
import json
import os
import sys


def figure(overall, *path):
    node = overall
    for key in path:
        if not isinstance(node, dict) or key not in node:
            return None
        node = node[key]
    return node


def cell(value):
    return "-" if value is None else "%.3g" % value


def main():
    ideal_dir, lab_dir, experiments = sys.argv[1], sys.argv[2], sys.argv[3:]
    for experiment in experiments:
        runs = [json.load(open(os.path.join(d, experiment, "summary.json"))) for d in (ideal_dir, lab_dir)]
        print("%s (ideal / **lab**), all frames:\n" % experiment)
        print("| detector | found (ideal / lab) | t err mean vs truth [mm] | r err mean vs truth [deg] | "
              "t err mean vs arm-reported [mm] | r err vs arm-reported [deg] |")
        print("|---|---|---|---|---|---|")
        for detector in sorted(runs[1]["detectors"]):
            o = [r["detectors"].get(detector, {}).get("overall", {}) for r in runs]
            found = " / ".join(("%d/%d" % (x.get("detected", 0), x.get("frames", 0))) if x else "-" for x in o)
            found = found.rsplit(" / ", 1)
            row = ["%s / **%s**" % (found[0], found[1])]
            for path in (("translation_mm", "mean"), ("rotation_deg", "mean"), ("arm", "translation_mm", "mean"),
                         ("arm", "rotation_deg", "mean")):
                row.append("%s / **%s**" % (cell(figure(o[0], *path)), cell(figure(o[1], *path))))
            print("| %s | %s |" % (detector, " | ".join(row)))
        print()


if __name__ == "__main__":
    main()
