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
