# libapriltag 3.3 with a Gaussian blur of 0.8 px before the quad fit (libapriltag's advice for
# noisy images); everything else is the library default (configs/detectors/apriltag.yaml).
# Measured (tests/baseline_refinement_test.cc and configs/detectors/apriltag.yaml's comment):
# corners closer to the label on clean renders and much faster on sensor-noise frames, slower
# on clean ones. Use it where frames are noisy, e.g. `ringsim bench --detector-config` or an
# experiment's `detectors: [{config: ../detectors/apriltag_quad_sigma.yaml, label: apriltag_qs}]`.
detector: apriltag
tag_family: tag36h11
quad_decimate: 2.0
quad_sigma: 0.8
refine_edges: true
nthreads: 1
decode_sharpening: 0.25
max_hamming: 2
