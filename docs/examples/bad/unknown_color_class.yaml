# expect: unknown_color_class.yaml:20: rig.markers[2].color_class: unknown colour class 'purple' (rig.color_classes: red, green)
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
    - {id: r0, color_class: red, position_rig_m: [0.2, 0, 0.05], diameter_m: 0.04}
    - {id: g0, color_class: green, position_rig_m: [-0.1, 0.17, 0], diameter_m: 0.04}
    - id: p0
      position_rig_m: [-0.1, -0.17, 0.1]
      color_class: purple
      diameter_m: 0.04
