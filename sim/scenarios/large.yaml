# A large studio for scale tests: 16 witness cameras around a 12 m x 10 m set, one principal camera, 50 spot
# lamps in a lighting grid, 200 probe positions. Format: docs/formats.md "Scenario file".
format: lightcap.scenario/1
name: large-studio
seed: 1
start_time_ns: 1700000000000000000
fps: 10
heartbeat_interval_s: 1

studio:
  format: lightcap.studio/1
  name: stage-large
  cameras:
    - id: principal
      role: principal
      intrinsics:
        model: pinhole_brown_conrady
        image_width: 4096
        image_height: 2160
        params: [3000, 3000, 2047.5, 1079.5, -0.05, 0.01, 0, 0, 0]
    - id: probe
      role: probe
      intrinsics:
        model: kannala_brandt
        image_width: 6000
        image_height: 4000
        params: [1160, 1160, 2999.5, 1999.5, 0.02, -0.004, 0.0005, -0.00005]
  # A 1.05 m x 1.5 m circle grid: witnesses 6-9 m away still see 13-19 px circles.
  pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.15, circle_diameter_m: 0.1}
  rig:
    color_classes:
      - {name: red, hue_deg: [340, 20], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.8, 0.03, 0.02]}
      - {name: yellow, hue_deg: [40, 70], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.75, 0.6, 0.02]}
      - {name: green, hue_deg: [100, 150], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.03, 0.6, 0.05]}
      - {name: blue, hue_deg: [200, 250], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.02, 0.1, 0.8]}
    # 8 cm spheres: ~10 px across at 9 m.
    markers:
      - {id: r0, color_class: red, position_rig_m: [0.3, 0, 0], diameter_m: 0.08}
      - {id: y0, color_class: yellow, position_rig_m: [0, 0.3, 0.05], diameter_m: 0.08}
      - {id: g0, color_class: green, position_rig_m: [-0.3, 0, 0.1], diameter_m: 0.08}
      - {id: b0, color_class: blue, position_rig_m: [0, -0.3, 0.15], diameter_m: 0.08}
      - {id: r1, color_class: red, position_rig_m: [0.12, -0.12, 0.35], diameter_m: 0.08}
    T_rig_cam: {rotation_wxyz: [1, 0, 0, 0], translation_m: [0, 0, 0.15]}
  radiometric_alpha: -0.05

witness_ring:
  count: 16
  set_size_m: [12, 10]
  margin_m: 0.5
  height_m: 3.0
  look_at_m: [0, 0, 0.6]
  start_azimuth_deg: 11.25
  intrinsics:
    model: pinhole_brown_conrady
    image_width: 1920
    image_height: 1080
    params: [1150, 1150, 959.5, 539.5, -0.12, 0.05, 0.0002, -0.0001, -0.01]

placements:
  - {camera: principal, position_m: [0.5, -7.0, 2.5], look_at_m: [0.5, 0, 0.8]}

calibration:
  view_interval_s: 0.5
  generate:
    count: 80
    centre_min_m: [-3.5, -3.0, 0.9]
    centre_max_m: [3.5, 3.0, 2.0]
    max_tilt_deg: 20
    min_cameras: 2

probing:
  window_s: 1.0
  transit_s: 1.0
  path:
    count: 200
    layout: grid
    area_min_m: [-5.0, -4.0]
    area_max_m: [5.0, 4.0]
    height_m: [1.0, 1.8]
    max_tilt_deg: 10

# A lighting grid of 50 spots at 2.6-4.5 m, each aimed at a random point of the set.
lamps:
  - {id: l00, position_m: [-5.51, -4.61, 3.84], aim_at_m: [-3.42, 0.22, 0.76], peak_intensity: 2000, beam_angle_deg: 30, radius_m: 0.1}
  - {id: l01, position_m: [-4.37, -4.65, 3.39], aim_at_m: [-2.07, 0.31, 0.54], peak_intensity: 800, beam_angle_deg: 36, radius_m: 0.1}
  - {id: l02, position_m: [-2.92, -4.35, 2.72], aim_at_m: [0.68, -2.70, 0.65], peak_intensity: 1000, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l03, position_m: [-1.85, -4.38, 3.68], aim_at_m: [0.48, 1.09, 0.57], peak_intensity: 1000, beam_angle_deg: 45, radius_m: 0.1}
  - {id: l04, position_m: [-0.84, -4.27, 3.67], aim_at_m: [0.95, -0.02, 0.87], peak_intensity: 1500, beam_angle_deg: 55, radius_m: 0.1}
  - {id: l05, position_m: [0.65, -4.43, 3.17], aim_at_m: [2.36, 1.19, 0.67], peak_intensity: 2000, beam_angle_deg: 50, radius_m: 0.1}
  - {id: l06, position_m: [1.80, -4.49, 3.45], aim_at_m: [0.87, -2.56, 0.86], peak_intensity: 1000, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l07, position_m: [2.79, -4.41, 2.67], aim_at_m: [1.35, 1.59, 0.90], peak_intensity: 1000, beam_angle_deg: 55, radius_m: 0.1}
  - {id: l08, position_m: [4.32, -4.34, 3.70], aim_at_m: [-0.35, 2.04, 1.16], peak_intensity: 3000, beam_angle_deg: 70, radius_m: 0.1}
  - {id: l09, position_m: [5.50, -4.66, 3.93], aim_at_m: [1.18, 2.96, 1.08], peak_intensity: 3000, beam_angle_deg: 50, radius_m: 0.1}
  - {id: l10, position_m: [-5.47, -2.10, 2.64], aim_at_m: [-0.31, -1.99, 0.58], peak_intensity: 800, beam_angle_deg: 30, radius_m: 0.1}
  - {id: l11, position_m: [-4.04, -2.42, 3.07], aim_at_m: [-0.87, 2.23, 0.56], peak_intensity: 1500, beam_angle_deg: 70, radius_m: 0.1}
  - {id: l12, position_m: [-2.97, -1.97, 4.16], aim_at_m: [2.91, -1.33, 0.79], peak_intensity: 3000, beam_angle_deg: 55, radius_m: 0.1}
  - {id: l13, position_m: [-1.57, -1.93, 2.89], aim_at_m: [-2.59, -1.61, 0.66], peak_intensity: 2000, beam_angle_deg: 70, radius_m: 0.1}
  - {id: l14, position_m: [-0.79, -2.33, 2.88], aim_at_m: [0.28, 0.66, 0.72], peak_intensity: 3000, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l15, position_m: [0.82, -1.93, 3.84], aim_at_m: [1.92, -0.26, 1.11], peak_intensity: 1500, beam_angle_deg: 60, radius_m: 0.1}
  - {id: l16, position_m: [1.74, -2.44, 3.81], aim_at_m: [-3.50, -2.60, 0.65], peak_intensity: 500, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l17, position_m: [2.90, -2.47, 2.60], aim_at_m: [-2.79, -2.39, 0.75], peak_intensity: 500, beam_angle_deg: 30, radius_m: 0.1}
  - {id: l18, position_m: [4.42, -2.13, 2.88], aim_at_m: [-1.98, -0.92, 0.75], peak_intensity: 500, beam_angle_deg: 36, radius_m: 0.1}
  - {id: l19, position_m: [5.61, -1.90, 3.49], aim_at_m: [-0.13, -2.48, 0.57], peak_intensity: 3000, beam_angle_deg: 55, radius_m: 0.1}
  - {id: l20, position_m: [-5.54, 0.20, 2.91], aim_at_m: [-3.82, 2.71, 0.87], peak_intensity: 3000, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l21, position_m: [-4.17, -0.28, 3.60], aim_at_m: [3.83, 2.18, 0.99], peak_intensity: 2000, beam_angle_deg: 50, radius_m: 0.1}
  - {id: l22, position_m: [-3.08, -0.20, 4.07], aim_at_m: [0.26, 1.67, 0.73], peak_intensity: 2000, beam_angle_deg: 45, radius_m: 0.1}
  - {id: l23, position_m: [-1.61, 0.29, 4.22], aim_at_m: [2.45, 1.91, 1.02], peak_intensity: 800, beam_angle_deg: 45, radius_m: 0.1}
  - {id: l24, position_m: [-0.59, -0.09, 2.66], aim_at_m: [-3.78, -1.32, 0.68], peak_intensity: 1500, beam_angle_deg: 55, radius_m: 0.1}
  - {id: l25, position_m: [0.79, 0.13, 3.26], aim_at_m: [3.80, -2.52, 0.57], peak_intensity: 800, beam_angle_deg: 70, radius_m: 0.1}
  - {id: l26, position_m: [1.70, -0.01, 4.47], aim_at_m: [0.88, -2.99, 1.14], peak_intensity: 3000, beam_angle_deg: 55, radius_m: 0.1}
  - {id: l27, position_m: [2.75, 0.10, 4.33], aim_at_m: [2.26, 1.50, 0.83], peak_intensity: 1500, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l28, position_m: [4.37, -0.10, 4.12], aim_at_m: [3.77, -0.62, 0.78], peak_intensity: 3000, beam_angle_deg: 36, radius_m: 0.1}
  - {id: l29, position_m: [5.20, 0.30, 2.65], aim_at_m: [0.73, -0.21, 0.96], peak_intensity: 3000, beam_angle_deg: 70, radius_m: 0.1}
  - {id: l30, position_m: [-5.14, 1.99, 3.64], aim_at_m: [-3.83, 1.80, 1.01], peak_intensity: 2000, beam_angle_deg: 36, radius_m: 0.1}
  - {id: l31, position_m: [-4.05, 1.98, 4.47], aim_at_m: [-2.44, 2.24, 0.52], peak_intensity: 1000, beam_angle_deg: 45, radius_m: 0.1}
  - {id: l32, position_m: [-3.00, 2.36, 3.22], aim_at_m: [0.35, 2.01, 0.54], peak_intensity: 1500, beam_angle_deg: 55, radius_m: 0.1}
  - {id: l33, position_m: [-1.70, 2.39, 3.58], aim_at_m: [2.62, 2.27, 0.59], peak_intensity: 2000, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l34, position_m: [-0.59, 2.42, 4.08], aim_at_m: [0.87, 1.66, 0.60], peak_intensity: 1500, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l35, position_m: [0.67, 1.97, 2.72], aim_at_m: [1.46, 0.18, 0.84], peak_intensity: 2000, beam_angle_deg: 36, radius_m: 0.1}
  - {id: l36, position_m: [1.53, 2.01, 2.68], aim_at_m: [-3.22, -0.29, 0.52], peak_intensity: 1500, beam_angle_deg: 36, radius_m: 0.1}
  - {id: l37, position_m: [2.90, 2.48, 3.75], aim_at_m: [-2.40, -1.34, 0.86], peak_intensity: 2000, beam_angle_deg: 70, radius_m: 0.1}
  - {id: l38, position_m: [4.46, 2.32, 4.27], aim_at_m: [3.54, -1.44, 0.89], peak_intensity: 1500, beam_angle_deg: 45, radius_m: 0.1}
  - {id: l39, position_m: [5.18, 1.97, 3.44], aim_at_m: [-3.42, -1.56, 0.55], peak_intensity: 500, beam_angle_deg: 50, radius_m: 0.1}
  - {id: l40, position_m: [-5.16, 4.19, 3.96], aim_at_m: [1.28, -2.14, 1.12], peak_intensity: 800, beam_angle_deg: 70, radius_m: 0.1}
  - {id: l41, position_m: [-4.05, 4.16, 4.28], aim_at_m: [-2.70, 1.01, 0.66], peak_intensity: 2000, beam_angle_deg: 60, radius_m: 0.1}
  - {id: l42, position_m: [-3.06, 4.35, 3.28], aim_at_m: [-3.26, -0.80, 0.74], peak_intensity: 1500, beam_angle_deg: 70, radius_m: 0.1}
  - {id: l43, position_m: [-1.68, 4.33, 3.58], aim_at_m: [-1.64, 2.76, 0.58], peak_intensity: 500, beam_angle_deg: 45, radius_m: 0.1}
  - {id: l44, position_m: [-0.85, 4.26, 4.32], aim_at_m: [-2.55, 1.53, 1.07], peak_intensity: 1500, beam_angle_deg: 50, radius_m: 0.1}
  - {id: l45, position_m: [0.39, 4.65, 3.68], aim_at_m: [1.60, -2.46, 0.54], peak_intensity: 1500, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l46, position_m: [2.04, 4.26, 2.63], aim_at_m: [-3.29, -1.44, 0.93], peak_intensity: 500, beam_angle_deg: 45, radius_m: 0.1}
  - {id: l47, position_m: [2.86, 4.17, 2.62], aim_at_m: [3.95, -0.49, 1.14], peak_intensity: 500, beam_angle_deg: 40, radius_m: 0.1}
  - {id: l48, position_m: [4.22, 4.24, 2.81], aim_at_m: [-2.71, -2.70, 0.64], peak_intensity: 3000, beam_angle_deg: 50, radius_m: 0.1}
  - {id: l49, position_m: [5.28, 4.56, 3.15], aim_at_m: [0.00, -1.93, 0.74], peak_intensity: 1000, beam_angle_deg: 30, radius_m: 0.1}

noise:
  pattern_px: 0.1
  marker_px: 0.3
  blob_centroid_px: 0.1
  blob_brightness_rel: 0.01
  clock_offset_ns: 20000
