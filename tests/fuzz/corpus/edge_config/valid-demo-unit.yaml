format: lightcap.edge/1
unit_id: w0
camera_id: w0
mode: idle
source:
  kind: synthetic
  level: features
  scenario: default.yaml
  camera: w0
  speed: 4.000000
  time_origin_ns: 1766381000000000000
host:
  endpoint: tcp://127.0.0.1:7700
  curve:
    secret_key_file: keys/w0.key
    public_key_file: keys/w0.pub
    server_public_key_file: keys/host.pub
delivery:
  drain_timeout_s: 5
