# libapriltag 3.3 with its own defaults, written out (every key is optional).
# Measured alternative: quad_sigma: 0.8 (blur before the quad fit, libapriltag's advice for
# noisy images) puts corners closer to the label on clean renders (median 0.024-0.044 px
# against 0.040-0.061, worst 0.11-0.17 against 0.16-0.23; tests/baseline_refinement_test.cc)
# and is faster on sensor-noise frames (2048x2048: 18.9 against 136 ms at `sensor`, 71 against
# 155 at `sensor:16`) but slower on clean ones (10.5 against 6.6 ms):
#   ringsim bench --detector ring,apriltag --resolution 640x480,2048x2048 \
#     --noise clean,sensor,sensor:16 --frames 8 --detector-config FILE_WITH_quad_sigma_0.8
detector: apriltag
tag_family: tag36h11
quad_decimate: 2.0
quad_sigma: 0.0
refine_edges: true
nthreads: 1
decode_sharpening: 0.25
max_hamming: 2
