#!/usr/bin/env python3
"""Do two sweeps' summary.json files hold the same figures? Timings left out.

  python3 bench/compare_summaries.py OLD/summary.json NEW/summary.json [--digits N]

Walks both JSON trees in step and prints every path where they differ, numbers compared to N
significant digits (default 12: a re-run on another machine may move the last bits of a
sum). Fields that measure time on the machine that ran the sweep (keys ending in `_ms`, such
as every detector's `time_ms`) are skipped; everything else, the experiment file's path
(`config`) included, is compared. A key only the new file has is a difference, unless --allow-new-keys: then
it is listed as a field the new binary adds (a later summary schema) and does not count.
Prints "identical (N figures)" and exits 0, or the differences and exits 1.
"""
import argparse
import json
import math
import sys

def skipped(key):
    return key.endswith("_ms")


def same_number(a, b, digits):
    if a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)):
        return True
    scale = max(abs(a), abs(b))
    return abs(a - b) <= scale * 10.0 ** (1 - digits)


def walk(a, b, path, digits, out, counted, added):
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if skipped(key):
                continue
            if key not in a and added is not None:
                added.add(key)
                continue
            if key not in a or key not in b:
                out.append("%s.%s: only in %s" % (path, key, "old" if key in a else "new"))
                continue
            walk(a[key], b[key], "%s.%s" % (path, key), digits, out, counted, added)
    elif isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            out.append("%s: %d entries, now %d" % (path, len(a), len(b)))
            return
        for i, (x, y) in enumerate(zip(a, b)):
            walk(x, y, "%s[%d]" % (path, i), digits, out, counted, added)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        counted[0] += 1
        if not same_number(a, b, digits):
            out.append("%s: %r, now %r" % (path, a, b))
    else:
        counted[0] += 1
        if a != b:
            out.append("%s: %r, now %r" % (path, a, b))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("old")
    parser.add_argument("new")
    parser.add_argument("--digits", type=int, default=12)
    parser.add_argument("--allow-new-keys", action="store_true")
    args = parser.parse_args()
    with open(args.old) as f:
        old = json.load(f)
    with open(args.new) as f:
        new = json.load(f)
    out, counted = [], [0]
    added = set() if args.allow_new_keys else None
    walk(old, new, "", args.digits, out, counted, added)
    if added:
        print("fields only the new file has (not compared): %s" % ", ".join(sorted(added)))
    if not out:
        print("identical (%d figures)" % counted[0])
        return 0
    for line in out[:200]:
        print(line)
    print("%d of %d figures differ" % (len(out), counted[0]))
    return 1


if __name__ == "__main__":
    sys.exit(main())
