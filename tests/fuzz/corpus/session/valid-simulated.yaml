# lightcap session; format: docs/formats.md, "Session folder".
format: lightcap.session/1
kind: simulated
name: "fuzz-seed-studio"
level: features
scenario: "small.yaml"
seed: 1
start_time_ns: 1700000000000000000
lightcap_version: "0.1.0"
