# expect: unsupported_format.yaml:2: format: unsupported version 2 of lightcap.studio (this build reads 1)
format: lightcap.studio/2
cameras:
  - id: w0
    role: witness
    intrinsics: {model: pinhole_brown_conrady, image_width: 1920, image_height: 1080}
pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.04, circle_diameter_m: 0.03}
