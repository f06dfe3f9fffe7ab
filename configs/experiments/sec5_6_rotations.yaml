# Section 5.6 (Fig. 14): "At 2 m and 4 m, the marker is rotated 45 deg along the X-axis,
# Y-axis, and Z-axis of the camera, respectively. We take pictures every 5 deg"
# (configs/trajectories/paper_rotation.yaml), reached by the UR5e on its rail; each angle is
# compared with the first of its group. One frame per angle (the paper: ten).
name: sec5_6_rotations
description: Ring marker turned 0-45 deg about camera x, y and z at 2 and 4 m by the arm, 1 frame per angle.
paper: {section: "5.6"}
scene: scenes/paper_2048.yaml
markers: [{family: ring, id: 0, size_mm: 90}]
detectors: [ring, ring_paper]   # ring_paper: the ring detector with the paper's preset
trajectory: ../trajectories/paper_rotation.yaml
arm: {file: ../arms/ur5e.yaml}
frames_per_point: 1
seed: 561
