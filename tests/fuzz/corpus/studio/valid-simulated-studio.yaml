# lightcap studio description; format: docs/formats.md, "Studio description".
format: lightcap.studio/1
name: stage-a
cameras:
  - id: w0
    role: witness
    unit_id: edge-w0
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
  - id: w1
    role: witness
    unit_id: edge-w1
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
  - id: w2
    role: witness
    unit_id: edge-w2
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
  - id: principal
    role: principal
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 4096
      image_height: 2160
  - id: probe
    role: probe
    intrinsics:
      model: kannala_brandt
      image_width: 6000
      image_height: 4000
      params: [1160, 1160, 2999.5, 1999.5, 0.02, -0.004, 0.0005, -5.0e-05]
pattern:
  kind: asymmetric_circles
  rows: 11
  cols: 4
  spacing_m: 0.1
  circle_diameter_m: 0.07
rig:
  color_classes:
    - {name: red, hue_deg: [340, 20], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.8, 0.03, 0.02]}
    - {name: yellow, hue_deg: [40, 70], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.75, 0.6, 0.02]}
    - {name: green, hue_deg: [100, 150], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.03, 0.6, 0.05]}
    - {name: blue, hue_deg: [200, 250], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.02, 0.1, 0.8]}
  markers:
    - {id: r0, color_class: red, position_rig_m: [0.25, 0, 0], diameter_m: 0.05}
    - {id: y0, color_class: yellow, position_rig_m: [0, 0.25, 0.04], diameter_m: 0.05}
    - {id: g0, color_class: green, position_rig_m: [-0.25, 0, 0.08], diameter_m: 0.05}
    - {id: b0, color_class: blue, position_rig_m: [0, -0.25, 0.12], diameter_m: 0.05}
    - {id: r1, color_class: red, position_rig_m: [0.1, -0.1, 0.3], diameter_m: 0.05}
  T_rig_cam:
    rotation_wxyz: [0.9999904807207345, 0.0011661434582893807, 0.0023322869165787615, 0.0034984303748681425]
    translation_m: [0.002, -0.001, 0.152]
radiometric_alpha: -0.05
