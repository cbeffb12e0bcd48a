# expect: unknown_model.yaml:13: cameras[1].intrinsics.model: unknown camera model 'fishy' (allowed: pinhole_brown_conrady, kannala_brandt, pinhole_rational)
format: lightcap.studio/1
cameras:
  - id: w0
    role: witness
    intrinsics:
      model: pinhole_brown_conrady
      image_width: 1920
      image_height: 1080
  - id: probe
    role: probe
    intrinsics:
      model: fishy
      image_width: 6000
      image_height: 4000
pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.04, circle_diameter_m: 0.03}
