# OpenCV's own calibration sample set (samples/data/left01..14.jpg, Debian: opencv-doc,
# /usr/share/doc/opencv-doc/examples/data/): 9 x 6 inner corners (10 x 7 squares), 25 mm squares.
#   ringsim detect --detector checkerboard --detector-config configs/detectors/checkerboard_9x6.yaml \
#     --camera CAMERA.yaml /usr/share/doc/opencv-doc/examples/data/left01.jpg
detector: checkerboard
inner_corners: [9, 6]
square_mm: 25
method: classic          # the paper's: findChessboardCorners (adaptive threshold) + cornerSubPix
adaptive_thresh: true
normalize_image: true
max_boards: 1            # boards per image: OpenCV finds one per search; more paints each found board out and searches again
time_budget_ms: 10000     # per image; used up, no further board or full-size retry is searched and the detect line says "over_budget": true (0: none)
search_max_side_px: 0     # bounded search: find corners on a copy shrunk to this longer side, refine on the full image (0: off, the paper's full-size search)
