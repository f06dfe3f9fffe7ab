# A 7 x 6 checkerboard of 18 mm squares (size_mm = 7 x 18 = 126), 1.4 m away, tilted
# (cam_from_marker = Rx(180 deg) * Ry(30 deg) * Rx(15 deg)).
camera: {preset: jhsm130bs_1280x1024}
render: {samples_per_pixel: 16}
markers:
  - family: checkerboard
    squares: [7, 6]
    size_mm: 126
    cam_from_marker: {rvec_rad: [-2.78871190, -0.09837510, -0.74723310], translation_m: [0.0, 0.01, 1.4]}
background: {reflectance: 0.5, distance_m: 1.9}
seed: 5
