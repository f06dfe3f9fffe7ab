"""bench/compare_summaries.py: timings left out, every other figure compared, new keys only
with --allow-new-keys."""
import json
import os
import subprocess
import sys

SCRIPT = os.path.join(os.path.dirname(__file__), "..", "..", "bench", "compare_summaries.py")


def run(tmp_path, old, new, *flags):
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text(json.dumps(old))
    b.write_text(json.dumps(new))
    r = subprocess.run([sys.executable, SCRIPT, *flags, str(a), str(b)], capture_output=True, text=True)
    return r.returncode, r.stdout


BASE = {"detectors": {"ring": {"overall": {"translation_mm": {"mean": 0.25, "p95": 0.5}, "time_ms": {"mean": 7.0},
                                           "frames": 10}, "points": [{"t": 1.0}, {"t": 2.0}]}},
        "seed": 3}


def test_timings_are_left_out_and_the_rest_is_identical(tmp_path):
    new = json.loads(json.dumps(BASE))
    new["detectors"]["ring"]["overall"]["time_ms"]["mean"] = 9.5
    code, out = run(tmp_path, BASE, new)
    assert code == 0 and out.startswith("identical"), out


def test_a_changed_figure_is_named_by_its_path(tmp_path):
    new = json.loads(json.dumps(BASE))
    new["detectors"]["ring"]["points"][1]["t"] = 2.0000001
    code, out = run(tmp_path, BASE, new)
    assert code == 1 and ".detectors.ring.points[1].t" in out, out
    # The last digits of a sum are not a difference at the default 12 digits.
    new["detectors"]["ring"]["points"][1]["t"] = 2.0 + 1e-14
    assert run(tmp_path, BASE, new)[0] == 0


def test_new_keys_count_only_without_the_flag(tmp_path):
    new = json.loads(json.dumps(BASE))
    new["detectors"]["ring"]["overall"]["over_budget"] = 0
    assert run(tmp_path, BASE, new)[0] == 1
    code, out = run(tmp_path, BASE, new, "--allow-new-keys")
    assert code == 0 and "over_budget" in out, out
    # A key the old file has and the new one lost always counts.
    code, _ = run(tmp_path, new, BASE, "--allow-new-keys")
    assert code == 1


def test_lists_of_other_lengths_differ(tmp_path):
    new = json.loads(json.dumps(BASE))
    new["detectors"]["ring"]["points"].append({"t": 3.0})
    code, out = run(tmp_path, BASE, new)
    assert code == 1 and "2 entries, now 3" in out, out
