# lightcap probe captures; format: docs/formats.md, "Session folder".
format: lightcap.captures/1
camera_id: probe
captures:
  - probe_index: 0
    capture_timestamp_ns: 1700000033033333018
  - probe_index: 1
    capture_timestamp_ns: 1700000035033333018
  - probe_index: 2
    capture_timestamp_ns: 1700000037033333018
  - probe_index: 3
    capture_timestamp_ns: 1700000039033333018
