# expect: syntax_error.yaml:11: YAML syntax error at column 8: end of sequence flow not found
format: lightcap.studio/1
cameras:
  - id: w0
    role: witness
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
      params: [1400, 1400, 960, 540, 0, 0, 0, 0, 0
pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.04, circle_diameter_m: 0.03}
