# Section 5.7.1 (Table 6): relative error [% of distance] at three resolutions, 90 mm markers
# facing the camera, translated along x.
name: sec5_7_1_resolution
description: All four markers (90 mm) at 2 m, three cameras (640 x 480, 1280 x 1024, 2048 x 2048).
paper: {section: "5.7.1", tables: [6]}
scene: scenes/paper_2048.yaml
markers:
  - {family: ring, id: 0, size_mm: 90}
  - {family: apriltag, id: 0, size_mm: 90}
  - {family: aruco, id: 1, size_mm: 90}
  - {family: checkerboard, size_mm: 90}
detectors: [ring, apriltag, aruco, checkerboard]
sweep:
  camera: [jhsm130bs_640x480, jhsm130bs_1280x1024, ts4mcl_180m_25mm]
  distance_m: [2.0]
  offset_x_mm: [-100, -50, 0, 50, 100]
frames_per_point: 2
seed: 571
