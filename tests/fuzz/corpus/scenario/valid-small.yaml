# A small real studio: 6 witness cameras around a 6 m x 5 m set, one principal camera, 4 tungsten spots,
# 30 probe positions. Format: docs/formats.md "Scenario file". Runs in seconds at --level features.
format: lightcap.scenario/1
name: fuzz-seed-studio
seed: 1
start_time_ns: 1700000000000000000
fps: 30  # witness units: a real camera module's rate; registration uses the ≈ 30 frames of each 1 s still window
heartbeat_interval_s: 1

studio:
  format: lightcap.studio/1
  name: stage-a
  cameras:
    # The film camera on its tripod at the front of the set, 1.7 m high; posed by `placements` below.
    - id: principal
      role: principal
      intrinsics:
        model: pinhole_brown_conrady
        image_width: 4096
        image_height: 2160
        params: [3000, 3000, 2047.5, 1079.5, -0.05, 0.01, 0, 0, 0]
    # Full-frame DSLR with a circular fisheye (~190 deg image circle, 4000 px across).
    - id: probe
      role: probe
      intrinsics:
        model: kannala_brandt
        image_width: 6000
        image_height: 4000
        params: [1160, 1160, 2999.5, 1999.5, 0.02, -0.004, 0.0005, -0.00005]
  # An A0-sized asymmetric circle grid (0.7 m x 1.0 m of circles): witnesses 3-5 m away see 18-25 px circles.
  pattern: {kind: asymmetric_circles, rows: 11, cols: 4, spacing_m: 0.1, circle_diameter_m: 0.07}
  rig:
    color_classes:
      - {name: red, hue_deg: [340, 20], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.8, 0.03, 0.02]}
      - {name: yellow, hue_deg: [40, 70], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.75, 0.6, 0.02]}
      - {name: green, hue_deg: [100, 150], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.03, 0.6, 0.05]}
      - {name: blue, hue_deg: [200, 250], min_saturation: 0.5, min_value: 0.25, rgb_linear: [0.02, 0.1, 0.8]}
    # A cross of 5 cm spheres around the camera, at different heights (not coplanar).
    markers:
      - {id: r0, color_class: red, position_rig_m: [0.25, 0, 0], diameter_m: 0.05}
      - {id: y0, color_class: yellow, position_rig_m: [0, 0.25, 0.04], diameter_m: 0.05}
      - {id: g0, color_class: green, position_rig_m: [-0.25, 0, 0.08], diameter_m: 0.05}
      - {id: b0, color_class: blue, position_rig_m: [0, -0.25, 0.12], diameter_m: 0.05}
      - {id: r1, color_class: red, position_rig_m: [0.1, -0.1, 0.3], diameter_m: 0.05}
    # The fisheye sits 15 cm above the rig origin, looking up along the rig's z axis.
    T_rig_cam: {rotation_wxyz: [1, 0, 0, 0], translation_m: [0, 0, 0.15]}
  radiometric_alpha: -0.05

witness_ring:
  count: 3
  set_size_m: [6, 5]
  margin_m: 0.5
  height_m: 2.5
  look_at_m: [0, 0, 0.6]
  start_azimuth_deg: 30
  intrinsics:
    model: pinhole_brown_conrady
    image_width: 1920
    image_height: 1080
    params: [1150, 1150, 959.5, 539.5, -0.12, 0.05, 0.0002, -0.0001, -0.01]

placements:
  - {camera: principal, position_m: [0.35, -4.0, 1.7], look_at_m: [0.35, 0, 0.8]}

# The board waved through the set for 80 s, a view every 0.5 s (160 views plus the floor view): a realistic
# capture, and what the 0.05° / 1 mm calibration bars need at 0.2 px (docs/calibration.md "Accuracy").
calibration:
  view_interval_s: 0.5
  floor_view_index: 0
  generate:
    count: 60
    centre_min_m: [-1.5, -1.2, 0.9]
    centre_max_m: [1.5, 1.2, 1.9]
    max_tilt_deg: 20
    min_cameras: 2
    seed: 1

probing:
  window_s: 1.0
  transit_s: 1.0
  stream_transit: true
  path:
    count: 4
    layout: grid
    area_min_m: [-2.5, -2.0]
    area_max_m: [2.5, 2.0]
    height_m: [1.0, 1.8]
    max_tilt_deg: 10
    seed: 1

# Hand-eye calibration of T_rig_cam: the pattern stands upright facing the most witnesses, the probe photographs
# it from 8 stations 0.6-1.5 m in front of it (docs/registration.md "Hand-eye calibration of T_rig_cam").
hand_eye:
  window_s: 1.0
  transit_s: 1.0
  stations: {count: 5, distance_m: [0.6, 1.5], max_off_axis_deg: 35, max_tilt_deg: 20, seed: 1}

# studio.yaml's T_rig_cam is the CAD value: 0.5 deg and 3 mm off the truth.
rig_nominal_error: {rotation_deg: 0.5, translation_mm: 3}

# Tungsten Fresnel spots (radius 10 cm) between 1.8 m and 3.9 m, aimed into the set.
lamps:
  - {id: key, position_m: [2.8, -2.2, 3.6], aim_at_m: [0, 0, 1.0], peak_intensity: 2000, beam_angle_deg: 50, radius_m: 0.1}
  - {id: fill, position_m: [-3.0, -1.8, 2.4], aim_at_m: [0.3, 0.2, 1.2], peak_intensity: 800, beam_angle_deg: 60, radius_m: 0.1}

noise:
  pattern_px: 0.1
  marker_px: 0.3
  blob_centroid_px: 0.1
  blob_brightness_rel: 0.01
  clock_offset_ns: 20000
  sensor:
    witness: {read_sigma: 1.5, shot_gain: 0.05}
    probe: {read_sigma: 0.00002}

# A dim studio around the lamps (about 1/500 of a lamp's pixel value).
probe_environment:
  zenith_rgb: [0.0001, 0.0001, 0.00012]
  horizon_rgb: [0.00008, 0.00007, 0.00006]
  floor_rgb: [0.00004, 0.00004, 0.00004]
  wall_variation: 0.2
