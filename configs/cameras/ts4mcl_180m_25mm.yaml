# The paper's main camera (Yu et al. 2021, section 5): i-tek TS4MCL-180M/C, 2048 x 2048
# pixels of 5.5 um, HC2505A prime lens f = 25 mm, so fx = fy = 25 mm / 5.5 um = 4545.45 px.
# Principal point at the image centre in OpenCV's pixel-centre convention:
# cx = cy = (2048 - 1) / 2 = 1023.5. The paper gives no calibrated distortion: none here.
camera:
  width: 2048
  height: 2048
  fx: 4545.45
  fy: 4545.45
  cx: 1023.5
  cy: 1023.5
  distortion: [0, 0, 0, 0, 0]

# Optics and sensor (used when a scene has an `optics:` / `sensor:` section; `sensor: {}`
# takes these values as they are). Sources and assumptions:
#  - The TS4MCL-180M's 2048 x 2048 pixels of 5.5 um at up to 180 fps match the CMOSIS
#    (ams) CMV4000 global-shutter sensor; we assume that sensor. Values marked [CMV4000] are
#    quoted from memory of its public datasheet (not re-checked here: no network):
#    full well 13.5 ke-, temporal dark noise 13 e- rms, dark current 125 e-/s at 25 C,
#    QE x fill factor 60 % at 550 nm, PRNU < 1 % rms, 10-bit output at 0.075 DN/e-
#    (unity analog gain), so the full well spans the 10-bit range.
#  - HC2505A: 25 mm prime; the paper gives no aperture. f/4 is assumed. Focus at 3 m is the
#    paper's (section 5.2). Transmittance 0.9, black level 8 DN, DSNU 10 e- (datasheet bound
#    "FPN < 0.1 % of full swing" = 13.5 e-) are assumed.
optics:
  focal_length_mm: 25        # HC2505A (paper)
  f_number: 4                # assumed
  focus_distance_m: 3.0      # paper, section 5.2
  pixel_pitch_um: 5.5        # paper / CMV4000
  psf: diffraction           # Airy at wavelength_nm; a real lens adds aberrations (psf: gaussian)
  wavelength_nm: 550
  vignetting: cos4
  transmittance: 0.9         # assumed
sensor:
  quantum_efficiency: 0.6    # [CMV4000] QE x FF at 550 nm
  full_well_e: 13500         # [CMV4000]
  read_noise_e: 13           # [CMV4000]
  dark_current_e_per_s: 125  # [CMV4000] at 25 C
  dsnu_e: 10                 # assumed, below the datasheet bound of 13.5 e-
  prnu: 0.01                 # [CMV4000] upper bound
  gain_dn_per_e: 0.075       # [CMV4000] 10-bit mode, unity gain
  black_level_dn: 8          # assumed
  bit_depth: 10              # [CMV4000] 10-bit mode (the 149-180 fps mode)
  output_bit_depth: 8
