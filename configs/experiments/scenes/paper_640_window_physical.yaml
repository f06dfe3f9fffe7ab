# The paper's camera (configs/cameras/ts4mcl_180m_25mm.yaml: 25 mm lens, 5.5 um pixels, so
# fx = fy = 4545.45 px; f/4 Airy PSF, focus 3 m with thin-lens defocus, CMV4000 sensor noise)
# read out through a 640 x 640 window centred on the optical axis, under 3000 lx. Same optics,
# sensor and pixel scale as the full 2048 x 2048 sensor, 1/10 of its pixels (and render time):
# a 90 mm ring marker's rings (0.87 S across) fit the window from 0.7 m. Not simulated by the
# window: cos^4 vignetting beyond 320 px from the axis (the full sensor's corners, 1450 px out,
# lose ~1 % more light) and the window's placement off the axis. The optics and sensor sections
# repeat the preset's values because an explicit camera does not load a preset's physics.
camera: {width: 640, height: 640, fx: 4545.45, fy: 4545.45, cx: 319.5, cy: 319.5,
         distortion: [0, 0, 0, 0, 0]}
render: {samples_per_pixel: 4}
markers:
  - {family: ring, id: 0, size_mm: 90, cam_from_marker: {rvec_rad: [3.14159265358979, 0, 0], translation_m: [0, 0, 2.0]}}
exposure_us: 2000
light: {illuminance_lux: 3000}
optics:
  focal_length_mm: 25
  f_number: 4
  focus_distance_m: 3.0
  pixel_pitch_um: 5.5
  psf: diffraction
  wavelength_nm: 550
  vignetting: cos4
  transmittance: 0.9
sensor:
  quantum_efficiency: 0.6
  full_well_e: 13500
  read_noise_e: 13
  dark_current_e_per_s: 125
  dsnu_e: 10
  prnu: 0.01
  gain_dn_per_e: 0.075
  black_level_dn: 8
  bit_depth: 10
  output_bit_depth: 8
seed: 1
