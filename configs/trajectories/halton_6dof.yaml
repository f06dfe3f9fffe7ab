# Low-discrepancy 6-DoF sweep: 256 Halton points over a box of camera-frame positions and
# turns about the camera axes (applied to the face-on pose as Rz * Ry * Rx). Every prefix
# of the sequence covers the box evenly, so a sweep cut short is still a fair sample.
name: halton_6dof
groups:
  - type: halton
    name: halton
    count: 256
    first_index: 1         # index 0 is the box's corner
    x_m: [-0.3, 0.3]
    y_m: [-0.3, 0.3]
    z_m: [1.5, 4.5]
    rx_deg: [-40, 40]
    ry_deg: [-40, 40]
    rz_deg: [-180, 180]
    mount: rail
    start: {rvec_deg: [180, 0, 0]}
