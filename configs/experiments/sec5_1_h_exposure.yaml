# Section 5.1 (Fig. 6): the ring at 2 m under exposures 700-6400 us, ten images every 300 us.
# The ratio h itself is internal to the ring detector (not in MarkerDetection), so ringsim
# reports the ring's recognition rate and errors against exposure instead.
name: sec5_1_h_exposure
description: Ring marker, 2 m, exposure 700-6400 us in 300 us steps (paper Fig. 6).
paper: {section: "5.1"}
scene: scenes/paper_2048.yaml
markers: [{family: ring, id: 0, size_mm: 90}]
detectors: [ring, {name: ring, preset: paper}]
sweep:
  distance_m: [2.0]
  exposure_us: {from: 700, to: 6400, step: 300}
frames_per_point: 10
seed: 51
