format: lightcap.studio/1
name: stage-a
cameras:
  - id: w0
    role: witness
    unit_id: edge-w0
    curve_public_key: "Yne@$w-vo<fVvi]a<NY6T1ed:M$fCG*[IaLV{hID"
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
      params: [1400, 1400, 960, 540, -0.08, 0.02, 0, 0, 0]
    T_world_cam:
      rotation_wxyz: [0.332732087, -0.491456260, -0.666457863, 0.451213941]
      translation_m: [3.821, 1.182, 2.6]
  - id: probe
    role: probe
    intrinsics: {model: kannala_brandt, image_width: 6000, image_height: 4000}
pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.04, circle_diameter_m: 0.03}
rig:
  color_classes:
    - {name: red, hue_deg: [340, 20], min_saturation: 0.5, min_value: 0.25}
  markers:
    - {id: r0, color_class: red, position_rig_m: [0.2, 0, 0.05], diameter_m: 0.04}
    - {id: r1, color_class: red, position_rig_m: [-0.1, 0.17, 0], diameter_m: 0.04}
    - {id: r2, color_class: red, position_rig_m: [-0.1, -0.17, 0.1], diameter_m: 0.04}
radiometric_alpha: -0.12
