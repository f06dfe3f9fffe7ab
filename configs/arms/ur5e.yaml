# Universal Robots UR5e, standard DH (Universal Robots, "DH parameters for calculations of
# kinematics and dynamics", UR5e row; the same table as Corke's Robotics Toolbox UR5e model):
#   d1 = 0.1625, a2 = -0.425, a3 = -0.3922, d4 = 0.1333, d5 = 0.0997, d6 = 0.0996 m,
#   alpha = [90, 0, 0, 90, -90, 0] deg. Joint ranges: +-360 deg on every joint (UR5e data sheet).
#
# The lab (same frames as assets/lab/lab_scene.gltf): world z up, floor at z = 0, a table
# top at z = 0.75 m. The camera stands at the world origin, 1.2266 m high, looking along
# world +x. The arm base sits on the table 3.56 m away, on a rail along world x; at
# home_joints the flange faces the camera and the marker centre is 3.0 m in front of it on
# the optical axis (within 0.02 mm), upright (marker y = world z).
name: UR5e
convention: standard_dh
joints:
  - {a_m: 0.0,     d_m: 0.1625, alpha_deg: 90,  min_deg: -360, max_deg: 360}
  - {a_m: -0.425,  d_m: 0.0,    alpha_deg: 0,   min_deg: -360, max_deg: 360}
  - {a_m: -0.3922, d_m: 0.0,    alpha_deg: 0,   min_deg: -360, max_deg: 360}
  - {a_m: 0.0,     d_m: 0.1333, alpha_deg: 90,  min_deg: -360, max_deg: 360}
  - {a_m: 0.0,     d_m: 0.0997, alpha_deg: -90, min_deg: -360, max_deg: 360}
  - {a_m: 0.0,     d_m: 0.0996, alpha_deg: 0,   min_deg: -360, max_deg: 360}
# Elbow up, wrist clear of its singularity (q5 = -90 deg), flange z along base -x.
home_joints_deg: [0, -75, 105, 150, -90, 0]
world_from_base: {rvec_deg: [0, 0, 0], translation_m: [3.5593, 0.1333, 0.75]}
# The marker's printed face 10 mm in front of the flange (a mounting plate), turned half a
# turn about the flange axis so that it is upright at home.
flange_from_marker: {rvec_deg: [0, 0, 180], translation_m: [0, 0, 0.010]}
# Camera axes in the world: x = -y_world, y = -z_world, z = +x_world.
world_from_cam: {rvec_deg: [-69.28203230275511, 69.28203230275511, -69.28203230275511],
                 translation_m: [0, 0, 1.2266]}
# The paper's arm (§5.5): rotation accuracy 0.003 deg, translation accuracy 0.03 mm, used
# here as the per-axis standard deviation of the flange pose error.
repeatability: {translation_sigma_mm: 0.03, rotation_sigma_deg: 0.003}
# A linear rail under the base along the optical axis, so that the marker can be brought
# 0.5-7.2 m from the camera (paper §5.3) although the arm reaches only 0.85 m.
rail: {axis_world: [1, 0, 0], min_m: -3.0, max_m: 4.5, translation_sigma_mm: 0.0}
