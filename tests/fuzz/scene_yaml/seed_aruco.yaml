# One ArUco marker (DICT_4X4_50 id 7, 90 mm black border), 1.6 m away, tilted and turned
# (cam_from_marker = Rx(180 deg) * Rx(-20 deg) * Rz(15 deg)).
camera: {preset: jhsm130bs_1280x1024}
render: {samples_per_pixel: 16}
markers:
  - family: aruco
    dictionary: DICT_4X4_50
    id: 7
    size_mm: 90
    cam_from_marker: {rvec_rad: [2.77089337, -0.36479503, 0.06432321], translation_m: [0.04, 0.0, 1.6]}
background: {reflectance: 0.5, distance_m: 2.1}
seed: 4
