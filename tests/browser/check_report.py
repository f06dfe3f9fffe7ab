"""ctest `report_browser` (label browser): a sweep's report.html opened in headless Chromium.

Runs a small sweep (ring and ArUco, two distances, two yaw angles), then checks that
report.html is self-contained (no file it links to), asks Chromium for the rendered DOM of a
copy that measures every inline plot after layout (each <svg class="ringsim-plot"> laid out
with a size, each series path with a length), and takes a screenshot that must show the
plots' series colours (the ring's and ArUco's, from validate/svg_plot.cc) and not be blank. The headline and the first plot must lie within the first screen (1280 x 900)
and the first table must be the ranked summary with its column groups.

usage: check_report.py RINGSIM_BINARY CHROMIUM SOURCE_DIR WORK_DIR
"""

import json
import os
import re
import shutil
import subprocess
import sys

import numpy as np

RING_COLOUR = (0x00, 0x72, 0xb2)   # validate/svg_plot.cc, kFamilies
ARUCO_COLOUR = (0x00, 0x9e, 0x73)
FIRST_SCREEN = (1280, 900)  # the window a reader opens the report in

MEASURE = """
<script>
window.addEventListener('load', () => {
  const plots = [...document.querySelectorAll('svg.ringsim-plot')].map(svg => {
    const box = svg.getBoundingClientRect();
    const series = [...svg.querySelectorAll('path.series')].map(p => ({
      name: p.getAttribute('data-name'), length: p.getTotalLength(),
      width: p.getBBox().width, height: p.getBBox().height}));
    const figure = svg.closest('figure');
    return {src: figure ? figure.getAttribute('data-src') : null, width: box.width, height: box.height,
            series: series};
  });
  // The answer on the first screen: the headline paragraph and the first plot.
  const headline = document.querySelector('p.headline');
  const first = document.querySelector('svg.ringsim-plot');
  const box = e => { if (!e) return null; const r = e.getBoundingClientRect();
                     return {top: r.top + window.scrollY, bottom: r.bottom + window.scrollY,
                             width: r.width, height: r.height}; };
  const firstScreen = {headline: box(headline), headline_text: headline ? headline.innerText : '',
                       first_plot: box(first),
                       first_plot_src: first && first.closest('figure') ? first.closest('figure').getAttribute('data-src') : null,
                       first_table_headers: [...(document.querySelector('table') || document.body).querySelectorAll('th')].map(t => t.innerText),
                       viewport: {width: window.innerWidth, height: window.innerHeight}};
  const pre = document.createElement('pre');
  pre.id = 'ringsim-check';
  pre.textContent = JSON.stringify({plots: plots, text_length: document.body.innerText.length, first_screen: firstScreen});
  document.body.appendChild(pre);
});
</script>
"""


def chromium(binary, work, *args):
    command = [binary, "--headless", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
               "--no-first-run", "--disable-extensions", "--disable-background-networking",
               "--hide-scrollbars", "--user-data-dir=" + os.path.join(work, "profile"), *args]
    result = subprocess.run(command, capture_output=True, text=True, timeout=120)
    if result.returncode != 0:
        sys.exit(f"chromium failed ({result.returncode}): {' '.join(command)}\n{result.stderr[-2000:]}")
    return result.stdout


def colour_pixels(image, rgb, tol=40):
    bgr = np.array(rgb[::-1], dtype=np.int32)
    return int(np.sum(np.all(np.abs(image[:, :, :3].astype(np.int32) - bgr) <= tol, axis=2)))


def main():
    ringsim, browser, _source, work = sys.argv[1:5]
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    # A small ideal camera (640 x 512), so the sweep costs seconds, not a minute.
    scene = os.path.join(work, "scene.yaml")
    with open(scene, "w") as f:
        f.write("camera: {width: 640, height: 512, fx: 1200, fy: 1200, cx: 319.5, cy: 255.5, "
                "distortion: [0, 0, 0, 0, 0]}\n"
                "render: {samples_per_pixel: 16}\n"
                "markers: [{family: ring, id: 0, size_mm: 90, cam_from_marker: "
                "{rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 1]}}]\n"
                "background: {reflectance: 0.5}\nseed: 1\n")
    config = os.path.join(work, "browser.yaml")
    with open(config, "w") as f:
        f.write("name: browser\n"
                "description: ring and ArUco, 1-2 m, 0 and 30 deg (the browser test).\n"
                "scene: scene.yaml\n"
                "markers: [{family: ring, size_mm: 90}, {family: aruco, id: 1, size_mm: 90}]\n"
                "detectors: [ring, aruco]\n"
                "sweep: {distance_m: [1.0, 2.0], yaw_deg: [0, 30]}\n"
                "frames_per_point: 1\nseed: 4\n")
    out = os.path.join(work, "sweep")
    subprocess.run([ringsim, "sweep", "--config", config, "--out", out, "--progress", "none"],
                   check=True, timeout=600)
    report = os.path.join(out, "report.html")
    html = open(report).read()

    # Self-contained: every plot inline, nothing fetched from beside the page.
    plot_files = sorted(os.listdir(os.path.join(out, "plots")))
    assert len(plot_files) >= 2, plot_files
    assert html.count('<figure class="plot"') == len(plot_files), "every plot inline"
    assert not re.search(r'<img|<link|<script|(?<![-\w])src="|href="(?!#)', html), "no external resource"
    assert "Render conditions" in html and "ideal camera" in html
    assert "bootstrap interval" in html

    # The rendered DOM of a copy that measures the laid-out plots.
    check = os.path.join(work, "check.html")
    with open(check, "w") as f:
        f.write(html.replace("</body>", MEASURE + "</body>"))
    dom = chromium(browser, work, "--window-size=%d,%d" % FIRST_SCREEN, "--virtual-time-budget=5000",
                   "--dump-dom", "file://" + check)
    found = re.search(r'<pre id="ringsim-check">(.*?)</pre>', dom, re.S)
    assert found, "the page's script did not run:\n" + dom[-2000:]
    result = json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert result["text_length"] > 500, result
    # The answer is on the first screen (1280 x 900): the headline names a detector and an
    # error with its interval, and the first plot (the error against the swept axis, with
    # intervals) is whole above the fold; the first table is the ranked summary.
    first = result["first_screen"]
    assert first["headline"] and first["first_plot"], first
    assert first["headline"]["bottom"] <= FIRST_SCREEN[1], first
    assert first["first_plot"]["bottom"] <= FIRST_SCREEN[1] and first["first_plot"]["height"] > 100, first
    assert first["first_plot_src"] == "plots/error_vs_distance.svg", first
    headline = first["headline_text"]
    assert headline.startswith("Answer:"), headline
    assert re.search(r"\b(ring|aruco)\b", headline) and "95 % interval" in headline and " mm" in headline, headline
    headers = first["first_table_headers"]
    for group in ("accuracy", "detection", "time"):
        assert group in headers, headers
    assert headers.index("accuracy") < headers.index("detection") < headers.index("time"), headers
    # The table's first row is the headline's detector.
    table = html[html.index("<table>"):html.index("</table>")]
    first_row = re.findall(r"<tr><td>1</td><td>([^<]+)</td>", table)
    assert first_row and first_row[0] in headline, (first_row, headline)
    main_svg = open(os.path.join(out, "plots", "error_vs_distance.svg")).read()
    assert main_svg.count('class="interval"') >= 2, "the main plot draws its 95 % intervals"
    assert len(result["plots"]) == len(plot_files), result
    for plot in result["plots"]:
        assert plot["src"] in ["plots/" + f for f in plot_files], plot
        assert plot["width"] > 100 and plot["height"] > 100, plot
        assert plot["series"], plot
        for s in plot["series"]:
            assert s["length"] > 10 and s["width"] + s["height"] > 10, plot
        # Plots over the sweep axes have one line per detector (the ring-shape plots: ring only).
        if not plot["src"].startswith("plots/delta_phi") and not plot["src"].startswith("plots/h_vs"):
            assert sorted(s["name"] for s in plot["series"]) == ["aruco", "ring"], plot

    # The screenshot: not blank, and both series colours drawn.
    shot = os.path.join(work, "report.png")
    chromium(browser, work, "--window-size=1200,4000", "--screenshot=" + shot, "file://" + report)
    import cv2
    image = cv2.imread(shot, cv2.IMREAD_UNCHANGED)
    assert image is not None, shot
    non_white = float(np.mean(np.any(image[:, :, :3] < 200, axis=2)))
    ring, aruco = colour_pixels(image, RING_COLOUR), colour_pixels(image, ARUCO_COLOUR)
    print(f"report_browser: {len(result['plots'])} plots drawn; screenshot {image.shape[1]}x{image.shape[0]}, "
          f"{100 * non_white:.1f} % non-white, ring-colour px {ring}, aruco-colour px {aruco}")
    assert non_white > 0.01, "blank page"
    assert ring > 100 and aruco > 100, "series colours missing from the screenshot"


if __name__ == "__main__":
    main()
