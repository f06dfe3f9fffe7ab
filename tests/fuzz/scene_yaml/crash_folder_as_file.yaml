# The project's lab (assets/lab/lab_scene.gltf): room, rail, carriage table, a tripod behind
# the camera, and the UR5e (configs/arms/ur5e.yaml) carrying a 90 mm ringyaml) carrying a 90 mm ring marker in front of
# the fixed camera (paper Â§5.5).
#
# Frames: the world is the lab's (z up, floor z = 0; scene/scene.h). The camera stands at
# world_from_cam (the arm file's: origin, 1.2266 m high, looking along world +x). The glTF
# file is y up, so it is loaded with world_from_gltf = RotX(+90 deg). The carried marker
# (markers[0]) has no cam_from_marker: it comes from the joints,
#   cam_from_marker = cam_from_world * world_from_base * base_from_flange(q) * flange_from_marker
# with the arm's repeatability noise. A marker given here WITH cam_from_marker would stay
# camera-relative, as in the simple scenes.
camera: {preset: jhsm130bs_1280x1024}
render: {samples_per_pixel: 16}
gltf:
  # The room without the arm: the links come from the arm section, posed at its joints.
  - file: ../../assets/lab/lab_scene.glÿc
    world_from_gltf: {rvec_deg: [90, 0, 0]}
    nodes: [floor, walls, rail, table, camera_stand]
arm:
  file: ../arms/ur5e.yaml
  # Home is [0, -75, 105, 150, -90, 0] (marker 3.0 m away on the optical axis, facing the
  # camera); the wrist is turned a little so that the marker is tilted and off-centre.
  joints_deg: [4, -75, 105, 150, -80, 10]
  marker: 0                       # index into markers below
  links:
    file: ../../assets/  # sigma from the arm file: 0.03 mm, 0.003 deg
# Shading: the key light at the camera (faces turned away from it are darker) and a lamp
# under the ceiling behind the marker (camera frame, 1.5 m above the optical axis), which
# libut not the marker's printed face (it lies behind that plane).
light:
  illuminance_lux: 800
  ambient_fraction: 0.3
  point_lights: [{position_m: [0.3, -1.5, 3.8], intensity_cd: 1500}]
markers:
  - family: ring
    id: 0
    size_mm: 90
seed: 11
