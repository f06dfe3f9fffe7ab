# Base scene: the 640 x 480 setting of the JHSM130Bs camera, uniform backdrop (no plane).
camera: {preset: jhsm130bs_640x480}
render: {samples_per_pixel: 4}
markers:
  - {family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 2.0]}}
seed: 1
