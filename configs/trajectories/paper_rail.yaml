# Paper §5.3: "the printed multi-markers paper is slowly moved from 0.5 to 7.2 m" while the
# camera captures continuously; recognition rate per distance. Beyond the arm's reach, so
# the rail carries the arm; 0.1 m steps.
name: paper_rail
groups:
  - {type: distance, name: rail, from_m: 0.5, to_m: 7.2, step_m: 0.1, frames: 1, mount: rail,
     start: {rvec_deg: [180, 0, 0], translation_m: [0, 0, 0.5]}}
