# Base scene: the paper's 1280 x 1024 JHSM130Bs camera, uniform backdrop (no plane).
camera: {preset: jhsm130bs_1280x1024}
render: {samples_per_pixel: 4}
markers:
  - {family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 2.0]}}
seed: 1
