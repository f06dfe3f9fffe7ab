# All four families in one image, 90 mm each (checkerboard: 7 x 6 squares of 90/7 mm),
# 2 m from the 1280 x 1024 camera, each facing it with a small tilt of its own.
camera: {preset: jhsm130bs_1280x1024}
render: {samples_per_pixel: 16}
markers:
  - family: ring          # top left in the image, tilted 10 deg about x
    id: 0
    size_mm: 90
    cam_from_marker: {rvec_rad: [-2.96705973, 0, 0], translation_m: [-0.1, -0.09, 2.0]}
  - family: apriltag      # top right, turned 30 deg in plane
    tag_family: tag36h11
    id: 0
    size_mm: 90
    cam_from_marker: {rvec_rad: [3.03454548, -0.81310401, 0], translation_m: [0.1, -0.09, 2.0]}
  - family: aruco         # bottom left, tilted -25 deg about y
    dictionary: DICT_4X4_50
    id: 1
    size_mm: 90
    cam_from_marker: {rvec_rad: [3.06712436, 0, -0.67996510], translation_m: [-0.1, 0.09, 2.0]}
  - family: checkerboard  # bottom right, Ry(20 deg) * Rx(20 deg)
    squares: [7, 6]
    size_mm: 90
    cam_from_marker: {rvec_rad: [-2.75408632, -0.08562786, -0.48561973], translation_m: [0.1, 0.09, 2.0]}
background: {reflectance: 0.5, distance_m: 2.4}
seed: 6
