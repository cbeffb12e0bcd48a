# expect: wrong_type.yaml:8: cameras[0].intrinsics.image_width: expected an integer, got '1920px'
format: lightcap.studio/1
cameras:
  - id: w0
    role: witness
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920px
      image_height: 1080
pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.04, circle_diameter_m: 0.03}
