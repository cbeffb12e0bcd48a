# Example studio description (docs/formats.md, "Studio description"): a 6 x 6 m stage seen by six witness
# cameras on a 4 m circle, a 4K principal camera and a fisheye probe DSLR on a rig of six coloured markers.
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
      params: [1402.5, 1401.8, 961.2, 538.7, -0.081, 0.021, 0.0002, -0.0001, 0.0]
    T_world_cam:
      rotation_wxyz: [0.332732087, -0.491456260, -0.666457863, 0.451213941]
      translation_m: [3.821, 1.182, 2.6]
  - id: w1
    role: witness
    unit_id: edge-w1
    curve_public_key: "rq:rM>}U?@Lns47E1%kR.o@n%FcmmsL/@{H8]yf7"
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
      params: [1398.1, 1397.9, 958.4, 541.3, -0.078, 0.019, -0.0003, 0.0001, 0.0]
    T_world_cam:
      rotation_wxyz: [0.061557054, -0.093047531, -0.828801832, 0.548306857]
      translation_m: [0.887, 3.9, 2.7]
  - id: w2
    role: witness
    unit_id: edge-w2
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
      params: [1405.0, 1404.6, 963.0, 536.9, -0.083, 0.024, 0.0001, 0.0002, -0.002]
    T_world_cam:
      rotation_wxyz: [0.217329053, -0.336117985, 0.769549893, -0.497579887]
      translation_m: [-2.934, 2.718, 2.8]
  - id: w3
    role: witness
    unit_id: edge-w3
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
      params: [1399.7, 1399.2, 960.1, 539.5, -0.080, 0.020, 0.0, 0.0, 0.0]
    T_world_cam:
      rotation_wxyz: [0.451213941, -0.666457863, 0.491456260, -0.332732087]
      translation_m: [-3.821, -1.182, 2.6]
  - id: w4
    role: witness
    unit_id: edge-w4
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
      params: [1401.2, 1400.9, 959.6, 540.2, -0.079, 0.022, 0.0001, -0.0002, 0.001]
    T_world_cam:
      rotation_wxyz: [0.548306857, -0.828801832, 0.093047531, -0.061557054]
      translation_m: [-0.887, -3.9, 2.7]
  # Not calibrated yet: model and image size only, no parameters and no pose.
  - id: w5
    role: witness
    unit_id: edge-w5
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
      params: [3120.0, 3120.0, 2048.0, 1080.0, -0.032, 0.011, 0.0, 0.0, 0.0]
    T_world_cam:
      # 4x4 row-major form: 3.5 m in front of the stage, 1.6 m high, looking at (0, 0, 1.2).
      matrix: [1, 0, 0, 0,
               0, -0.113546591, 0.993532673, -3.5,
               0, -0.993532673, -0.113546591, 1.6,
               0, 0, 0, 1]
  # The fisheye probe DSLR: an equidistant-like lens, f ≈ 2000 px / (π/2); its pose comes from the rig.
  - id: probe
    role: probe
    intrinsics:
      model: kannala_brandt
      image_width: 6000
      image_height: 4000
      params: [1273.2, 1273.2, 3000.0, 2000.0, 0.021, -0.0048, 0.0011, -0.00021]
# OpenCV's acircles pattern (4 circles per row, 11 rows) printed with 40 mm spacing.
pattern:
  kind: asymmetric_circles
  rows: 11
  cols: 4
  spacing_m: 0.04
  circle_diameter_m: 0.03
rig:
  color_classes:
    - {name: red, hue_deg: [340, 20], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.8, 0.05, 0.04]}
    - {name: green, hue_deg: [90, 150], min_saturation: 0.45, min_value: 0.2, rgb_linear: [0.05, 0.6, 0.08]}
    - {name: blue, hue_deg: [200, 260], min_saturation: 0.45, min_value: 0.2, rgb_linear: [0.04, 0.1, 0.75]}
  # Marker centres in the rig frame (z up along the probe's optical axis); not coplanar.
  markers:
    - {id: r0, color_class: red, position_rig_m: [0.2, 0.0, 0.05], diameter_m: 0.04}
    - {id: r1, color_class: red, position_rig_m: [-0.1, 0.17, 0.0], diameter_m: 0.04}
    - {id: g0, color_class: green, position_rig_m: [-0.1, -0.17, 0.1], diameter_m: 0.04}
    - {id: g1, color_class: green, position_rig_m: [0.0, 0.0, 0.3], diameter_m: 0.04}
    - {id: b0, color_class: blue, position_rig_m: [0.15, 0.15, 0.2], diameter_m: 0.04}
    - {id: b1, color_class: blue, position_rig_m: [-0.15, -0.05, 0.25], diameter_m: 0.04}
  # Probe camera looking along the rig's +z, rotated 90° about it, lens 8 cm below the rig origin.
  T_rig_cam:
    rotation_wxyz: [0.7071067811865476, 0.0, 0.0, 0.7071067811865476]
    translation_m: [0.0, 0.0, -0.08]
  T_rig_cam_sigma: {rotation_deg: 0.2, translation_m: 0.002}
radiometric_alpha: -0.12
