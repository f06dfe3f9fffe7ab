# The paper's 2048 x 2048 camera with its preset optics (f/4 Airy, focus 3 m, cos^4
# vignetting) and sensor (CMV4000 values, 16-bit output) under 3000 lx: the scene of the
# exposure experiments (sections 5.1 and 5.3), where the exposure time changes the image.
camera: {preset: ts4mcl_180m_25mm}
render: {samples_per_pixel: 4}
markers:
  - {family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 2.0]}}
exposure_us: 2000
light: {illuminance_lux: 3000}
optics: {}
sensor: {output_bit_depth: 16}
seed: 1
