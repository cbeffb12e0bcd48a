# expect: missing_field.yaml:6: cameras[0].intrinsics.image_height: missing required field 'image_height'
format: lightcap.studio/1
cameras:
  - id: w0
    role: witness
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.04, circle_diameter_m: 0.03}
