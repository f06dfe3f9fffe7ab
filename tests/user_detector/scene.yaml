# The base scene of aruco_24.yaml: a 640 x 480 camera with a little barrel distortion (so a
# user's detector must read the camera's distortion to agree with the built-in), 8-bit ideal
# images, 4 samples per pixel.
camera: {width: 640, height: 480, fx: 800, fy: 800, cx: 319.5, cy: 239.5,
         distortion: [-0.05, 0.01, 0, 0, 0]}
render: {samples_per_pixel: 4, bit_depth: 8}
markers:
  - {family: aruco, id: 3, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 1.0]}}
background: {reflectance: 0.5, distance_m: 3}
seed: 1
