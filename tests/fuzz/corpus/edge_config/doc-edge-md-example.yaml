source:
  kind: synthetic
  level: features
  scenario: sim/scenarios/default.yaml
  camera: w0            # or edge-w0 (its unit id), or principal
  speed: 1
  time_origin_ns: 0
