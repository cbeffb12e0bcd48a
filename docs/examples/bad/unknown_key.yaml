# expect: unknown_key.yaml:8: cameras[0].intrinsics.image_widht: unknown field 'image_widht' (did you mean 'image_width'? known: model, image_width, image_height, params)
format: lightcap.studio/1
cameras:
  - id: w0
    role: witness
    intrinsics:
      model: pinhole_brown_conrady
      image_widht: 1920
      image_height: 1080
pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.04, circle_diameter_m: 0.03}
