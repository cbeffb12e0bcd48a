#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and runs lightcap's main job.
#
# Today (foundation) that is: validate the example studio description, convert its cameras into an OpenCV
# calibration file, and probe libcamera through the edge daemon. As the pipeline lands this becomes
# `lightcap demo`: a simulated studio with real edge processes, end to end to lights.json.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh >/dev/null
out="${1:-out/demo}"
mkdir -p "$out"
echo "== lightcap $(build/bin/lightcap version | cut -d' ' -f2): example studio"
build/bin/lightcap check docs/examples/studio.yaml --calibration-out "$out/calibration.yaml"
echo "== edge unit: libcamera"
build/bin/lightcap-edge --list-cameras 2>/dev/null
echo "== outputs in $out/"
