# Section 5.6 (Fig. 13): relative accuracy of moves. "At 2 m, the marker moves +-200 mm in
# steps of 50 mm along both the X and Y-axis. At 4 m ... 400 mm in steps of 100 mm"
# (configs/trajectories/paper_xy.yaml), reached by the UR5e on its rail; each move is compared
# with the first position of its group. Two frames per position (the paper: ten).
name: sec5_6_moves
description: Ring marker moved along camera x and y at 2 and 4 m by the arm, 2 frames per position.
paper: {section: "5.6", tables: [13]}
scene: scenes/paper_2048.yaml
markers: [{family: ring, id: 0, size_mm: 90}]
detectors: [ring, ring_paper]   # ring_paper: the ring detector with the paper's preset
trajectory: ../trajectories/paper_xy.yaml
arm: {file: ../arms/ur5e.yaml}
frames_per_point: 2
seed: 56
