# Section 5.6: "The experimental distance varies from 2 to 4 m, and the movement interval of
# the Circular-ring marker is 0.1 m. We considered 21 groups and captured ten images per
# group" (configs/trajectories/paper_z.yaml, one group per distance), reached by the UR5e on
# its rail. Two images per distance here.
name: sec5_6_z
description: Ring marker moved along the optical axis 2-4 m every 0.1 m by the arm on its rail, 2 frames per distance.
paper: {section: "5.6", tables: [14]}
scene: scenes/paper_2048.yaml
markers: [{family: ring, id: 0, size_mm: 90}]
detectors: [ring, ring_paper]   # ring_paper: the ring detector with the paper's preset
trajectory: ../trajectories/paper_z.yaml
arm: {file: ../arms/ur5e.yaml}
frames_per_point: 2
seed: 562
