# Section 5.1 (Fig. 6): "we use a light source of a certain intensity and adjust the exposure
# time ... 700-6400 us and take ten images every 300 us. Then, we calculate the average value
# of the threshold h for each circular ring." The ring at 2 m under 3000 lx, the paper's
# camera with its preset optics and sensor (scenes/paper_2048_physical.yaml). The ring
# detector reports h per ring (MarkerDetection::ring_shapes); the report plots h per ring
# against exposure. Run here with 600 us steps and 2 images per step (paper: 300 us, 10).
name: sec5_1_h_exposure
description: Ring marker, 2 m, 3000 lx, exposure 700-6100 us in 600 us steps, 2 frames each (paper Fig. 6).
paper: {section: "5.1"}
scene: scenes/paper_2048_physical.yaml
markers: [{family: ring, id: 0, size_mm: 90}]
detectors: [ring, ring_paper]   # ring_paper: the ring detector with the paper's preset
sweep:
  distance_m: [2.0]
  exposure_us: {from: 700, to: 6100, step: 600}
frames_per_point: 2
seed: 51
