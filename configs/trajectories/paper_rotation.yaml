# Paper §5.6: "At 2 m and 4 m, the marker is rotated 45 deg along the X-axis, Y-axis, and
# Z-axis of the camera, respectively. We take pictures every 5 deg." Ten images per angle.
# The marker turns about a camera axis through its own centre, starting face-on.
name: paper_rotation
groups:
  - {type: rotate, name: rx_2m, axis: x, from_deg: 0, to_deg: 45, step_deg: 5, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 2.0]}}
  - {type: rotate, name: ry_2m, axis: y, from_deg: 0, to_deg: 45, step_deg: 5, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 2.0]}}
  - {type: rotate, name: rz_2m, axis: z, from_deg: 0, to_deg: 45, step_deg: 5, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 2.0]}}
  - {type: rotate, name: rx_4m, axis: x, from_deg: 0, to_deg: 45, step_deg: 5, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 4.0]}}
  - {type: rotate, name: ry_4m, axis: y, from_deg: 0, to_deg: 45, step_deg: 5, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 4.0]}}
  - {type: rotate, name: rz_4m, axis: z, from_deg: 0, to_deg: 45, step_deg: 5, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 4.0]}}
