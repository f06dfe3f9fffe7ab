# A wide-angle camera with real radial and tangential distortion (OpenCV
# [k1, k2, p1, p2, k3]; barrel, monotonic over the whole image: d(r radial(r))/dr > 0.8 at
# the corners), a checkerboard off-centre where distortion bends its rows, and a ring marker
# in the middle.
camera:
  width: 1280
  height: 1024
  fx: 1400
  fy: 1400
  cx: 643.2
  cy: 508.7
  distortion: [-0.25, 0.12, 0.001, -0.0015, -0.02]
render: {samples_per_pixel: 16}
markers:
  - family: checkerboard
    squares: [7, 6]
    size_mm: 210
    cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [-0.16, -0.12, 0.8]}
  - family: ring
    id: 0
    size_mm: 90
    cam_from_marker: {rvec_rad: [2.95213143, 0, 1.07448797], translation_m: [0.12, 0.08, 0.8]}
background: {reflectance: 0.5, distance_m: 1.2}
seed: 7
