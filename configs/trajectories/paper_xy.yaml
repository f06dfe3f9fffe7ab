# Paper §5.6 (Yu et al. 2021): "At 2 m, the marker moves +-200 mm in steps of 50 mm along
# both the X and Y-axis. At 4 m, the marker moves similarly but it moves 400 mm in steps of
# 100 mm." Ten images per position. One group per sweep: the validator measures each pose
# relative to the group's first (the paper's "initial pose of each group").
# The rail brings the arm base to the distance; the arm makes the lateral moves.
name: paper_xy
groups:
  - {type: translate, name: x_2m, axis: x, from_mm: -200, to_mm: 200, step_mm: 50, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 2.0]}}
  - {type: translate, name: y_2m, axis: y, from_mm: -200, to_mm: 200, step_mm: 50, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 2.0]}}
  - {type: translate, name: x_4m, axis: x, from_mm: -400, to_mm: 400, step_mm: 100, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 4.0]}}
  - {type: translate, name: y_4m, axis: y, from_mm: -400, to_mm: 400, step_mm: 100, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 4.0]}}
