# libapriltag 3.3 with its own defaults, written out (every key is optional).
detector: apriltag
tag_family: tag36h11
quad_decimate: 2.0
quad_sigma: 0.0
refine_edges: true
nthreads: 1
decode_sharpening: 0.25
max_hamming: 2
