# The paper's 640 x 480 setting of the JHSM130Bs camera (section 5.7.1).
# Assumed (the paper states neither): the 5.2 um sensor of jhsm130bs_1280x1024.yaml read
# out with 2 x 2 binning over a centred 1280 x 960 window, i.e. 10.4 um effective pixels,
# behind the same 25 mm lens: fx = fy = 25 mm / 10.4 um = 2403.85 px; principal point at
# the centre, no distortion.
camera:
  width: 640
  height: 480
  fx: 2403.85
  fy: 2403.85
  cx: 319.5
  cy: 239.5
  distortion: [0, 0, 0, 0, 0]
