# The paper's second camera (section 5.7.1) at full resolution: JHSM130Bs, 1280 x 1024.
# Assumed (the paper states neither): a 1/2" 1.3 MP sensor with 5.2 um pixels (MT9M001
# class) behind the same 25 mm prime lens as the main camera, so
# fx = fy = 25 mm / 5.2 um = 4807.69 px; principal point at the centre, no distortion.
camera:
  width: 1280
  height: 1024
  fx: 4807.69
  fy: 4807.69
  cx: 639.5
  cy: 511.5
  distortion: [0, 0, 0, 0, 0]

# Optics and sensor (used when a scene has an `optics:` / `sensor:` section). Everything here
# is ASSUMED: the paper names the camera only. We take a 1/2" 1.3 MP 5.2 um rolling-shutter
# CMOS of the MT9M001 class; from memory of that class's public product brief (unverified):
# SNR_max ~45 dB gives a full well of ~10^4.5 = 31.6 ke-, dynamic range ~68 dB gives
# 31.6 ke- / 10^(68/20) = 12.6 e- read noise; 10-bit ADC. QE 0.4, dark current 100 e-/s,
# DSNU 10 e-, PRNU 1.5 % are typical values, not measurements. Its rolling shutter reads one
# row per ~32 us (1524 clocks at 48 MHz); scenes that want it set
# `motion: {rolling_shutter_line_us: 32}`.
optics:
  focal_length_mm: 25
  f_number: 4
  focus_distance_m: 3.0
  pixel_pitch_um: 5.2
  psf: diffraction
  wavelength_nm: 550
  vignetting: cos4
  transmittance: 0.9
sensor:
  quantum_efficiency: 0.4
  full_well_e: 31600
  read_noise_e: 12.6
  dark_current_e_per_s: 100
  dsnu_e: 10
  prnu: 0.015
  gain_dn_per_e: 0.032       # 31.6 ke- -> 1011 DN + black level in 10 bits
  black_level_dn: 8
  bit_depth: 10
  output_bit_depth: 8
