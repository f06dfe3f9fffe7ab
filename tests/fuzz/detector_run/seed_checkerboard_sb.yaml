# The default 7 x 6 board (DESIGN §3) found with cv::findChessboardCornersSB instead of the
# paper's findChessboardCorners + cornerSubPix.
detector: checkerboard
method: sb
sb_accuracy: true
sb_exhaustive: false
max_boards: 1            # boards per image: OpenCV finds one per search; more paints each found board out and searches again
