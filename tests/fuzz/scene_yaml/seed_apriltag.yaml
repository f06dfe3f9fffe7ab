# One AprilTag (tag36h11 id 3, 90 mm black border), 1.8 m away, tilted
# (cam_from_marker = Rx(180 deg) * Rx(25 deg) * Ry(-20 deg)).
camera: {preset: jhsm130bs_1280x1024}
render: {samples_per_pixel: 16}
markers:
  - family: apriltag
    tag_family: tag36h11
    id: 3
    size_mm: 90
    cam_from_marker: {rvec_rad: [-2.66881577, -0.10432601, 0.47058423], translation_m: [-0.03, 0.02, 1.8]}
background: {reflectance: 0.5, distance_m: 2.3}
seed: 3
