# What the lab's frame-to-frame sources do to Table 5's repeatability (section 5.5): one ring
# (90 mm) facing the paper's 2048 x 2048 ideal camera at 4 m, 12 frames per condition, each
# condition one group (its first frame the reference, as in Table 5); the conditions share
# frame seeds. Conditions: ideal, lab (all three) and each of JPEG, temporal noise and
# vibration alone (the preset's values, configs/lab/paper_lab.yaml); the arm's repeatability
# (0.03 mm, 0.003 deg) in every condition, as in sec5_5_repeatability. No calibration: what
# is fixed cancels in a repeatability. docs/results/lab/README.md reads the result.
#   nice build/ringsim sweep --config configs/experiments/lab_repeatability_sources.yaml \
#       --out out/lab_repeatability_sources --threads 2
name: lab_repeatability_sources
description: Repeatability (relative to each condition's first frame) of a 90 mm ring at 4 m on the ideal 2048 x 2048 camera, under the lab's frame-to-frame sources one at a time.
scene: scenes/paper_2048.yaml
markers:
  - {family: ring, id: 0, size_mm: 90}
detectors: [ring]
sweep:
  distance_m: [4.0]
frames_per_point: 12
arm_repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
lab:
  jpeg: {quality: 75}
  temporal_noise: {sigma_dn: 2.5}
  vibration: {translation_sigma_mm: 0.013, rotation_sigma_deg: 0.0024}
error_budget: true
error_budget_marginals: false
seed: 55
