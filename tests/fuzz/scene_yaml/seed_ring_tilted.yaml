# One ring marker, 90 mm, 1.5 m away, tilted 40 deg about its own y axis
# (cam_from_marker = Rx(180 deg) * Ry(40 deg)), slightly off-centre.
camera: {preset: jhsm130bs_1280x1024}
render: {samples_per_pixel: 16}
markers:
  - family: ring
    id: 0
    size_mm: 90
    cam_from_marker: {rvec_rad: [2.95213143, 0, 1.07448797], translation_m: [0.02, -0.01, 1.5]}
background: {reflectance: 0.4, distance_m: 2.0}
seed: 2
