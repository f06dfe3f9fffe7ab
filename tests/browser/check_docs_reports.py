"""ctest `docs_reports_browser` (label browser): every published sweep report opens on its answer.

Each docs/results/**/report.html written by `ringsim sweep` (its report.md starts with
"# ringsim report:") is opened in headless Chromium at 1280 x 900; the headline ("Answer: ...")
and the first plot must both lie inside that first screen. Reports of other kinds (the camera
twin's) are listed as skipped. Every report that fails is named, then the test fails.

tests/browser/docs_reports_pending.txt lists the folders whose reports predate the headline
(their runs were not repeated yet), each with its reason: they are checked too, and the test
fails when one of them opens on its answer (so the list only shrinks) as when a report not on
it does not.

usage: check_docs_reports.py CHROMIUM SOURCE_DIR WORK_DIR
"""

import json
import os
import re
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from check_report import FIRST_SCREEN, MEASURE, chromium  # noqa: E402


def sweep_reports(results):
    for root, _dirs, files in sorted(os.walk(results)):
        if "report.html" not in files or "report.md" not in files:
            continue
        with open(os.path.join(root, "report.md")) as f:
            sweep = f.readline().startswith("# ringsim report:")
        yield os.path.join(root, "report.html"), sweep


def first_screen(browser, work, report):
    with open(report) as f:
        html = f.read()
    check = os.path.join(work, "check.html")
    with open(check, "w") as f:
        f.write(html.replace("</body>", MEASURE + "</body>"))
    dom = chromium(browser, work, "--window-size=%d,%d" % FIRST_SCREEN, "--virtual-time-budget=5000",
                   "--dump-dom", "file://" + check)
    found = re.search(r'<pre id="ringsim-check">(.*?)</pre>', dom, re.S)
    if not found:
        return None
    return json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))["first_screen"]


def problems_of(first):
    if first is None:
        return ["the page's script did not run"]
    out = []
    headline, plot = first["headline"], first["first_plot"]
    if not headline or not first["headline_text"].startswith("Answer:"):
        out.append("no headline")
    elif headline["bottom"] > FIRST_SCREEN[1]:
        out.append("the headline ends at %d px" % headline["bottom"])
    if not plot:
        out.append("no plot")
    elif plot["bottom"] > FIRST_SCREEN[1] or plot["height"] <= 100:
        out.append("the first plot (%s) spans %d-%d px" % (first["first_plot_src"], plot["top"], plot["bottom"]))
    return out


def pending_folders(path):
    """Folder prefixes (relative to docs/results) whose reports are not regenerated yet."""
    out = []
    with open(path) as f:
        for line in f:
            line = line.split("#", 1)[0].strip()
            if line:
                out.append(line.rstrip("/") + "/")
    return out


def main():
    browser, source, work = sys.argv[1:4]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    results = os.path.join(source, "docs", "results")
    pending = pending_folders(os.path.join(os.path.dirname(os.path.abspath(__file__)), "docs_reports_pending.txt"))
    failed, now_on_answer, checked = [], [], 0
    for report, sweep in sweep_reports(results):
        name = os.path.relpath(report, results)
        if not sweep:
            print("skipped (not a sweep report): " + name)
            continue
        checked += 1
        problems = problems_of(first_screen(browser, work, report))
        is_pending = any(name.startswith(p) for p in pending)
        tag = ("pending " if is_pending else "") + ("FAIL " if problems else "ok   ")
        print(tag + name + (": " + "; ".join(problems) if problems else ""))
        if problems and not is_pending:
            failed.append(name)
        if not problems and is_pending:
            now_on_answer.append(name)
    print("docs_reports_browser: %d sweep reports, %d not on their answer outside the pending list, "
          "%d on it that now are" % (checked, len(failed), len(now_on_answer)))
    assert checked > 0, "no sweep report under " + results
    if failed:
        sys.exit("not on their answer in the first %d x %d: %s" % (FIRST_SCREEN + (", ".join(failed),)))
    if now_on_answer:
        sys.exit("regenerated, take them off tests/browser/docs_reports_pending.txt: " + ", ".join(now_on_answer))


if __name__ == "__main__":
    main()
