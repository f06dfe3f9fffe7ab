# Section 5.6 (Fig. 13): relative accuracy of moves. At 2 m and 4 m the marker moves along x
# from -200 to +200 mm in 50 mm steps (the paper uses 100 mm steps over 400 mm at 4 m); each
# move is compared with the first position of its distance (groups: [distance_m]).
name: sec5_6_moves
description: Ring marker moved along x at 2 and 4 m, 10 frames per position, relative to the first.
paper: {section: "5.6"}
scene: scenes/paper_2048.yaml
markers: [{family: ring, id: 0, size_mm: 90}]
detectors: [ring, {name: ring, preset: paper}]
sweep:
  distance_m: [2.0, 4.0]
  offset_x_mm: {from: -200, to: 200, step: 50}
frames_per_point: 10
groups: [distance_m]
arm_repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
seed: 56
