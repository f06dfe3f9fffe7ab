# Paper §5.6: "The experimental distance varies from 2 to 4 m, and the movement interval of
# the Circular-ring marker is 0.1 m. We considered 21 groups and captured ten images per
# group." One group per distance. The arm alone reaches 0.85 m, so the rail moves its base.
name: paper_z
groups:
  - {type: distance, name: z, from_m: 2.0, to_m: 4.0, step_m: 0.1, grouping: pose, frames: 10,
     mount: rail, start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 2.0]}}
