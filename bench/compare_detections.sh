#!/usr/bin/env bash
# Are two ringsim binaries' detections the same? Runs `ringsim detect --detector
# ring,ring_paper,apriltag,aruco,checkerboard` with both on every input of an input list
# (bench/compare_inputs.txt: the photographs of tests/photos/manifest.yaml, seeded renders of
# the shipped scenes and the speed bench's frames, each with its camera) and compares the
# output lines with their time fields (time_ms, steps_ms) and `detect`'s configuration
# advice (hint) dropped. Prints "identical" and
# exits 0, or prints each differing line pair and exits 1; 2 on bad arguments.
#   bash bench/compare_detections.sh BASE_BIN NEW_BIN [INPUTS] [DETECTORS]
# The inputs are rendered once, by BASE_BIN, so both binaries see the same pixels. A line
# that a detector cut short on its time budget ("over_budget", the checkerboard's) depends
# on the machine's load, not on the binary: such pairs are listed and not counted. The
# checkerboard runs on inputs up to CHECKERBOARD_MAX_MP megapixels (default 1).
set -euo pipefail
if [ $# -lt 2 ]; then
  echo "usage: bash bench/compare_detections.sh BASE_BIN NEW_BIN [INPUTS] [DETECTORS]" >&2
  exit 2
fi
root="$(cd "$(dirname "$0")/.." && pwd)"
base="$(realpath "$1")"; new="$(realpath "$2")"
inputs="$(realpath "${3:-$root/bench/compare_inputs.txt}")"
detectors="${4:-ring,ring_paper,apriltag,aruco,checkerboard}"
for f in "$base" "$new" "$inputs"; do
  [ -e "$f" ] || { echo "compare_detections: $f: no such file" >&2; exit 2; }
done
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# Copies, so that a rebuild during the run cannot change either binary half way.
cp "$base" "$work/base_bin"; cp "$new" "$work/new_bin"
base="$work/base_bin"; new="$work/new_bin"
cd "$root"

# Step 1. The jobs: one line "CAMERA SKIP IMAGE..." per detect call (SKIP: a detector not to
# run on these images, or -), rendered images under $work.
python3 - "$inputs" "$work" <<'PY' > "$work/jobs.txt"
import os, struct, sys, yaml

inputs, work = sys.argv[1], sys.argv[2]
checkerboard_max_mp = float(os.environ.get("CHECKERBOARD_MAX_MP", "1"))

def image_size(path):
    """(width, height) from a PNG's IHDR or a JPEG's SOF marker."""
    with open(path, "rb") as f:
        data = f.read()
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        return struct.unpack(">II", data[16:24])
    i = 2
    while i + 9 < len(data):
        if data[i] != 0xFF:
            i += 1
            continue
        marker = data[i + 1]
        if marker in (0xD8, 0x01) or 0xD0 <= marker <= 0xD7 or marker == 0xFF:
            i += 1 if marker == 0xFF else 2
            continue
        length = struct.unpack(">H", data[i + 2:i + 4])[0]
        if 0xC0 <= marker <= 0xCF and marker not in (0xC4, 0xC8, 0xCC):
            h, w = struct.unpack(">HH", data[i + 5:i + 9])
            return w, h
        i += 2 + length
    print(f"compare_detections: {path}: no image size found", file=sys.stderr)
    sys.exit(2)

def camera_file(width, height, fx):
    path = os.path.join(work, f"camera_{width}x{height}_{fx:g}.yaml")
    if not os.path.exists(path):
        with open(path, "w") as f:
            f.write(f"camera: {{width: {width}, height: {height}, fx: {fx!r}, fy: {fx!r}, "
                    f"cx: {0.5 * (width - 1)!r}, cy: {0.5 * (height - 1)!r}, "
                    f"distortion: [0, 0, 0, 0, 0]}}\n")
    return path

def skip_for(width, height):
    """The checkerboard's search takes minutes on images without a board beyond a megapixel
    (137 s of CPU on a 3264 x 2448 photograph, over 30 s on a 1280 x 1024 sensor-noise frame,
    with or without its time budget): it runs on images up to CHECKERBOARD_MAX_MP only."""
    return "checkerboard" if width * height > checkerboard_max_mp * 1e6 else "-"

def is_image(name):
    return name.lower().endswith((".png", ".jpg", ".jpeg"))

def manifest_images(path):
    """The manifest's images as BuildPhotoSet lists them: folders expanded, sorted, once each."""
    doc = yaml.safe_load(open(path))
    base = os.path.dirname(os.path.abspath(path))
    seen, out = set(), []
    for entry in doc["images"]:
        p = os.path.join(base, entry["path"])
        if os.path.isdir(p):
            files = sorted(os.path.join(p, n) for n in os.listdir(p) if is_image(n))
        elif os.path.exists(p):
            files = [p]
        else:
            print(f"compare_detections: {entry['path']}: not installed, skipped", file=sys.stderr)
            files = []
        for f in files:
            if f not in seen:
                seen.add(f)
                out.append(f)
    return out

n = 0
for line_no, line in enumerate(open(inputs), 1):
    words = line.split("#", 1)[0].split()
    if not words:
        continue
    kind, args = words[0], words[1:]
    n += 1
    if kind == "manifest" and len(args) == 1:
        by_size = {}
        for f in manifest_images(args[0]):
            by_size.setdefault(image_size(f), []).append(f)
        for (w, h), files in sorted(by_size.items()):
            print(camera_file(w, h, float(w)), skip_for(w, h), *files)
    elif kind == "scene" and len(args) == 3:
        print("RENDER", f"{work}/in{n}", args[0], args[1], args[2])
    elif kind == "bench" and len(args) == 4 and "x" in args[0]:
        w, h = (int(v) for v in args[0].split("x"))
        print("BENCH", f"{work}/in{n}", *args, skip_for(w, h))
    else:
        print(f"compare_detections: {inputs}:{line_no}: expected 'manifest FILE', "
              "'scene FILE FRAMES SEED' or 'bench WxH NOISE MARKERS SEED'", file=sys.stderr)
        sys.exit(2)
PY

# Step 2. Render the scenes and bench frames with BASE_BIN; every job becomes "CAMERA SKIP IMAGE...".
checkerboard_max_mp="${CHECKERBOARD_MAX_MP:-1}"
bench_preset_fx=4545.45  # configs/cameras/ts4mcl_180m_25mm.yaml, the bench's default preset
bench_preset_width=2048
: > "$work/detect_jobs.txt"
while read -r first rest; do
  case "$first" in
    RENDER)
      read -r dir scene frames seed <<< "$rest"
      "$base" render --scene "$scene" --out "$dir" --frames "$frames" --seed "$seed" > /dev/null 2> "$work/render.err" \
        || { cat "$work/render.err" >&2; exit 2; }
      for label in "$dir"/*.json; do
        size="$(python3 -c "import json,sys; c=json.load(open(sys.argv[1]))['camera']; print(c['width'] * c['height'])" "$label")"
        skip=-; [ "$size" -gt "$(python3 -c "print(int($checkerboard_max_mp * 1e6))")" ] && skip=checkerboard
        echo "$label $skip ${label%.json}.png" >> "$work/detect_jobs.txt"
      done
      ;;
    BENCH)
      read -r dir res noise markers seed skip <<< "$rest"
      mkdir -p "$dir"
      "$base" bench --detector ring --resolution "$res" --noise "$noise" --frame-markers "$markers" \
        --frames 1 --seed "$seed" --save-frames "$dir" > /dev/null 2> "$work/render.err" \
        || { cat "$work/render.err" >&2; exit 2; }
      w="${res%x*}"; h="${res#*x}"
      fx=$(python3 -c "print(repr($bench_preset_fx * $w / $bench_preset_width))")
      cam="$dir/camera.yaml"
      echo "camera: {width: $w, height: $h, fx: $fx, fy: $fx, cx: $(python3 -c "print(0.5*($w-1))"), cy: $(python3 -c "print(0.5*($h-1))"), distortion: [0, 0, 0, 0, 0]}" > "$cam"
      echo "$cam $skip $dir/bench_${res}_${noise}.png" >> "$work/detect_jobs.txt"
      ;;
    *) echo "$first $rest" >> "$work/detect_jobs.txt" ;;
  esac
done < "$work/jobs.txt"

# Step 3. Detect with both binaries; drop the time fields.
for which in base new; do
  bin="$base"; [ "$which" = new ] && bin="$new"
  : > "$work/$which.jsonl"
  while read -r cam skip images; do
    list="$(echo ",$detectors," | sed "s/,$skip,/,/; s/^,//; s/,\$//")"
    # shellcheck disable=SC2086
    "$bin" detect --detector "$list" --camera "$cam" $images 2> "$work/$which.err" \
      | jq -c 'del(.time_ms, .steps_ms, .hint, .detections[]?.time_ms)' >> "$work/$which.jsonl" \
      || { echo "compare_detections: $which failed on $cam:"; cat "$work/$which.err"; exit 1; }
  done < "$work/detect_jobs.txt"
done

# Step 4. Compare line by line.
python3 - "$work/base.jsonl" "$work/new.jsonl" "$work" <<'PY'
import json, sys
base = [json.loads(l) for l in open(sys.argv[1])]
new = [json.loads(l) for l in open(sys.argv[2])]
work = sys.argv[3]
if len(base) != len(new):
    print(f"different: {len(base)} lines from BASE_BIN, {len(new)} from NEW_BIN")
    sys.exit(1)
diffs, budget = 0, 0
for a, b in zip(base, new):
    if a == b:
        continue
    name = a.get("image", "").replace(work + "/", "") + " " + a.get("detector", "")
    if a.get("over_budget") or b.get("over_budget"):
        budget += 1
        print(f"not compared (over its time budget): {name}")
        continue
    diffs += 1
    print(f"different: {name}\n  base {json.dumps(a)}\n  new  {json.dumps(b)}")
images = len({l.get("image") for l in base})
if diffs:
    print(f"{diffs} of {len(base)} lines differ ({images} images)")
    sys.exit(1)
print(f"identical ({len(base) - budget} lines, {images} images"
      + (f", {budget} over budget not compared" if budget else "") + ")")
PY
