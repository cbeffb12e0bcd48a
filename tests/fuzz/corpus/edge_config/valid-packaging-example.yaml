# lightcap-edge configuration (docs/edge.md "Configuration"). Installed as /etc/lightcap/edge.yaml.
format: lightcap.edge/1
unit_id: edge-w0          # this unit: the ZeroMQ routing id and Header.unit_id; letters, digits, _ - .
camera_id: w0             # the witness camera in the studio description
mode: idle                # initial mode; the host switches it (idle | calibration | tracking)
processor: detector       # what runs on each frame: detector (markers, pattern) | frame_info
detector:
  studio: /etc/lightcap/studio.yaml   # the studio description: rig colour classes, calibration pattern
  yuv_matrix: bt601_limited           # the camera stream's encoding (libcamera: Smpte170m)
source:
  kind: libcamera         # libcamera | v4l2 | files | synthetic | pattern
  camera: ""              # libcamera camera id ("" = the first; lightcap-edge --list-cameras)
  width: 1920
  height: 1080
  fps: 30
host:
  endpoint: tcp://studio-host:7700
  curve:                  # keys: docs/edge.md "CURVE keys"
    secret_key_file: /etc/lightcap/keys/unit.key
    public_key_file: /etc/lightcap/keys/unit.pub
    server_public_key_file: /etc/lightcap/keys/host.pub
delivery:
  resend_buffer_bytes: 8388608   # features kept for resending while the host is away (8 MiB ≈ 2 min at 30 fps)
  resend_buffer_seconds: 30      # ... for at most this long
  reconnect_interval_ms: 100
  drain_timeout_s: 2             # at shutdown, wait this long for the host's last receipt
frame_queue: 2                   # frames waiting for the processor; older ones are dropped (frames_dropped)
heartbeat_period_s: 1
