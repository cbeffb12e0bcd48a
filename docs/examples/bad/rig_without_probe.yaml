# expect: rig_without_probe.yaml:9: rig: a rig carries the probe camera, but no camera has role 'probe'
format: lightcap.studio/1
cameras:
  - id: w0
    role: witness
    intrinsics: {model: pinhole_brown_conrady, image_width: 1920, image_height: 1080}
pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.04, circle_diameter_m: 0.03}
# A witness-only studio cannot have a rig: the rig carries the probe camera.
rig:
  color_classes:
    - {name: red, hue_deg: [340, 20]}
  markers:
    - {id: r0, color_class: red, position_rig_m: [0.2, 0, 0.05], diameter_m: 0.04}
    - {id: r1, color_class: red, position_rig_m: [-0.1, 0.17, 0], diameter_m: 0.04}
    - {id: r2, color_class: red, position_rig_m: [-0.1, -0.17, 0.1], diameter_m: 0.04}
