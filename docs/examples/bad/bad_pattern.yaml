# expect: bad_pattern.yaml:15: pattern.circle_diameter_m: must be in (0, 0.0565685) m (√2·spacing_m), got 0.06
format: lightcap.studio/1
cameras:
  - id: w0
    role: witness
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
pattern:
  kind: asymmetric_circles
  rows: 11
  cols: 4
  spacing_m: 0.04
  circle_diameter_m: 0.06
