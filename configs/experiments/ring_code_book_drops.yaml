# The companion of ring_code_book.yaml: what the 17-id default costs in detection rate
# where the t noise is largest (4-6 m, tilt 30-60 deg; see docs/results/ring_code_book/). Ids
# 0-4, which every code book decodes, under the same camera and exposures, read by the default
# preset (ids 0-16, max_t_error 0.006) and by the same detector with the code book before issue
# 17 (ids 0-4, max_t_error 0.03). A marker the second finds and the first misses was dropped by
# the tighter id check (or, rarely, by a retry that differs); 180 frames, ~3 minutes.
name: ring_code_book_drops
description: "Ring ids 0-4, 90 mm, 4-6 m, tilt 30-60 deg, exposure 400-6600 us, paper camera (640 x 640 window): the 17-id default against the first 5-id book."
scene: scenes/paper_640_window_physical.yaml
layout: separate
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: ring, id: 1, size_mm: 90}
  - {family: ring, id: 2, size_mm: 90}
  - {family: ring, id: 3, size_mm: 90}
  - {family: ring, id: 4, size_mm: 90}
detectors:
  - ring
  - {name: ring, label: ring_5ids, options: {code_book_size: 5, max_t_error: 0.03}}
sweep:
  distance_m: [4.0, 5.0, 6.0]
  yaw_deg: [30, 60]
  roll_deg: [0, 37]
  exposure_us: [400, 2000, 6600]
frames_per_point: 1
groups: none
seed: 171
