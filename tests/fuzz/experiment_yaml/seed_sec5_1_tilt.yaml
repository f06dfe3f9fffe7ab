# Section 5.1 (Fig. 7): "In the first frame, the marker plane is perpendicular to the camera's
# optical axis, and then the marker slowly rotates about 80 degrees along the camera's Y-axis"
# (859 frames). Delta-phi (inclination difference of the inner and outer edge of a ring)
# against u/v (outer ellipse axes ratio), and the paper's rule "u/v > 1.2 implies
# delta-phi < 3 deg". Here one frame every 4 deg from 0 to 80 deg at 2 m, 3000 lx, 2000 us.
name: sec5_1_tilt
description: Ring marker at 2 m turned 0-80 deg about the camera Y axis, one frame every 4 deg (paper Fig. 7).
paper: {section: "5.1"}
scene: scenes/paper_2048_physical.yaml
markers: [{family: ring, id: 0, size_mm: 90}]
detectors: [ring, ring_paper]   # ring_paper: the ring detector with the paper's preset
sweep:
  distance_m: [2.0]
  yaw_deg: {from: 0, to: 80, step: 4}
frames_per_point: 1
seed: 511
