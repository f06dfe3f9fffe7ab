# Paper §5.5: markers "at 0 deg and 45 deg" (the angle between the marker and the optical
# axis), "the measurement interval was 0.2 m in the range of 2-4 m", "22 groups and 100
# images per group". The paper does not say about which axis the 45 deg tilt turns; this
# file turns about the camera Y axis (the marker turns like a door), as in its §5.7.5 yaw.
name: paper_repeatability
groups:
  - {type: repeatability, name: rep, from_m: 2.0, to_m: 4.0, step_m: 0.2, tilts_deg: [0, 45],
     tilt_axis: y, frames: 100, mount: rail,
     start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 2.0]}}
