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
