# The default scene: one Circular-ring marker (id 0, 90 mm) 2 m in front of the paper's
# 1280 x 1024 camera, facing it (rvec (pi, 0, 0): marker z points back at the camera,
# marker y up in the image), 16 samples per pixel, ideal optics and sensor.
camera: {preset: jhsm130bs_1280x1024}
render: {samples_per_pixel: 16}
markers:
  - family: ring
    id: 0
    size_mm: 90
    cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 2.0]}
background: {reflectance: 0.5, distance_m: 2.5}
seed: 1
