# How many ring ids the cross ratio can carry. The 17 ids that the default preset
# decodes (core/marker_geometry.h RingCodeBookT ids 0-16: t = 0.50-0.82 every 0.02, a grid
# four times finer than the first five ids' 0.08) are rendered under the conditions a user
# meets, and the ring detector's decoded t (frames.csv `ring_t`, from the detection's own
# keypoints) is compared with the printed t. The report's "Ring code book" section gives the
# id-confusion matrix (true id x decoded id over every frame), the t error per condition and
# per id, and which nested code book (5, 17 or 33 ids) keeps 6 standard deviations of the
# worst condition inside its confusion distance (docs/results/ring_code_book/). The t error
# does not depend on the printed t (the per-id table checks it), so the figures also say what
# the 33-id book (0.01 apart) would do without rendering its 16 extra ids.
#
# Conditions: distance 2-6 m (outer ring radius 20-6.8 px), tilt 0, 30 and 60 deg about the
# camera's y axis, roll 0 and 37 deg about its z axis (the marker's edges off the pixel grid),
# exposure 400 us (the ring's lowest in sec5_3), 2000 us and 6600 us (the
# paper's highest) under 3000 lx. Blur is the lens's: f/4 focused at 3 m, so the defocus disk
# is ~4.7 px at 2 m, none at 3 m, ~2.4 px at 4 m, ~3.8 px at 5 m and ~4.7 px at 6 m
# (c = 9.47 px |z - 3| / z), on top of the Airy PSF; noise is the CMV4000 sensor's (shot,
# read, dark, DSNU, PRNU, 10-bit quantisation, 8-bit output). Why 2-6 m and not the paper's
# 0.5-7.2 m: on this camera the ring detector finds a 90 mm marker over about 2-5.5 m (probe
# runs at 0.7, 1.5 and 1.8 m, where the defocus disk is 31, 9.5 and 6.3 px, and at 6.5 and
# 7.2 m found almost nothing; sec5_2_distance finds 1.6-5.6 m with 67.5 mm markers); frames
# outside that range give no reading of t and cost the most render time (defocus).
# The camera is the paper's 2048 x 2048 one read through a 640 x 640 window on the optical
# axis (scenes/paper_640_window_physical.yaml), so a frame costs ~1/10 of a full-sensor frame;
# the marker sits on the axis. There is no lab preset yet (no fitted lab camera model, lab
# lighting or background): the lab's own error sources (print scale, paper flatness, JPEG,
# ambient light) are not in this study.
# 17 ids x 90 conditions = 1530 frames, one per (id, condition): each condition's t error
# statistics pool its 17 frames over the ids (each a different geometry; two frames of one pose
# would differ in sensor noise only, and pooling them would overstate the sample). About 20
# minutes with two workers on the shared 2-core machine.
name: ring_code_book
description: "Ring code-book capacity: the default code book's 17 ids (t = 0.50-0.82 every 0.02), 90 mm, 2-6 m, tilt 0-60 deg, exposure 400-6600 us, paper camera (640 x 640 window, defocus, sensor noise)."
scene: scenes/paper_640_window_physical.yaml
layout: separate
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: ring, id: 1, size_mm: 90}
  - {family: ring, id: 2, size_mm: 90}
  - {family: ring, id: 3, size_mm: 90}
  - {family: ring, id: 4, size_mm: 90}
  - {family: ring, id: 5, size_mm: 90}
  - {family: ring, id: 6, size_mm: 90}
  - {family: ring, id: 7, size_mm: 90}
  - {family: ring, id: 8, size_mm: 90}
  - {family: ring, id: 9, size_mm: 90}
  - {family: ring, id: 10, size_mm: 90}
  - {family: ring, id: 11, size_mm: 90}
  - {family: ring, id: 12, size_mm: 90}
  - {family: ring, id: 13, size_mm: 90}
  - {family: ring, id: 14, size_mm: 90}
  - {family: ring, id: 15, size_mm: 90}
  - {family: ring, id: 16, size_mm: 90}
# The default preset as shipped: ids 0-16 (0.02 apart), max_t_error 0.006.
detectors: [ring]
sweep:
  distance_m: [2.0, 3.0, 4.0, 5.0, 6.0]
  yaw_deg: [0, 30, 60]
  roll_deg: [0, 37]
  exposure_us: [400, 2000, 6600]
frames_per_point: 1
groups: none
seed: 17
