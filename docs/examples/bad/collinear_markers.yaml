# expect: collinear_markers.yaml:15: rig.markers: the markers are (nearly) collinear: all within 0.0005 m of one line (need ≥ 0.001 m off it)
format: lightcap.studio/1
cameras:
  - id: probe
    role: probe
    intrinsics:
      model: kannala_brandt
      image_width: 6000
      image_height: 4000
pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.04, circle_diameter_m: 0.03}
rig:
  color_classes:
    - {name: red, hue_deg: [340, 20]}
    - {name: green, hue_deg: [90, 150]}
  markers:
    - {id: r0, color_class: red, position_rig_m: [0, 0, 0], diameter_m: 0.04}
    - {id: g0, color_class: green, position_rig_m: [0.1, 0.0005, 0], diameter_m: 0.04}
    - {id: r1, color_class: red, position_rig_m: [0.3, 0, 0], diameter_m: 0.04}
