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
