# Section 5.6: rotations of 45 deg about the camera's y axis in 5 deg steps at 2 and 4 m,
# relative to the first frame of each distance.
name: sec5_6_rotations
description: Ring marker turned 0-45 deg about y at 2 and 4 m, relative to the first.
paper: {section: "5.6"}
scene: scenes/paper_2048.yaml
markers: [{family: ring, id: 0, size_mm: 90}]
detectors: [ring, {name: ring, preset: paper}]
sweep:
  distance_m: [2.0, 4.0]
  yaw_deg: {from: 0, to: 45, step: 5}
frames_per_point: 10
groups: [distance_m]
seed: 561
