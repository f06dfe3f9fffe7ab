# Base scene of the paper's experiments: the 2048 x 2048 camera (25 mm lens, focus 3 m), no
# background plane (a uniform backdrop), so markers can be swept from 0.5 to 7.2 m. The
# experiment replaces the markers; this one only makes the file a complete scene.
camera: {preset: ts4mcl_180m_25mm}
render: {samples_per_pixel: 4}
markers:
  - {family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 2.0]}}
seed: 1
