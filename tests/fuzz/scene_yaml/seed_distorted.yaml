# A wide-angle camera with real radial and tangential distortion (OpenCV
# [k1, k2, p1, p2, k3]; barrel, monotonic over the whole image: d(r radial(r))/dr > 0.8 at
# the corners): a large 7 x 6 checkerboard (50 mm squares) filling most of the frame, so its
# straight rows bend visibly toward the edges, and a tilted ring marker near a corner.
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
    size_mm: 350
    cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [-0.05, -0.02, 0.7]}
  - family: ring
    id: 0
    size_mm: 90
    cam_from_marker: {rvec_rad: [2.95213143, 0, 1.07448797], translation_m: [0.23, 0.17, 0.7]}
background: {reflectance: 0.5, distance_m: 1.2}
seed: 7
