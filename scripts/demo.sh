#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and runs `lightcap demo` (docs/serve.md): the default
# simulated studio with real processes — lightcap serve and one lightcap-edge per camera over tcp://127.0.0.1 with
# CURVE keys, calibration / probing / hand-eye phases driven live — then calibrate → handeye → register →
# estimate → compare (the paper's table) → export → report on the recording. Outputs under out/demo/ (or $1).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh >/dev/null
out="${1:-out/demo}"
build/bin/lightcap demo --out "$out"
echo "== edge unit: the cameras libcamera sees on this machine"
build/bin/lightcap-edge --list-cameras 2>/dev/null || true
