# expect: unknown_pattern_kind.yaml:11: pattern.kind: unknown value 'circles' (allowed: asymmetric_circles, chessboard)
format: lightcap.studio/1
cameras:
  - id: w0
    role: witness
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
pattern:
  kind: circles
  rows: 11
  cols: 4
  spacing_m: 0.04
