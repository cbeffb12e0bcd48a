#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and runs `lightcap demo` (docs/serve.md): the default
# simulated studio with real processes — lightcap serve and one lightcap-edge per camera over tcp://127.0.0.1 with
# CURVE keys, calibration / probing / hand-eye phases driven live — then calibrate → handeye → register →
# estimate → compare (the paper's table) → export → report on the recording. Outputs under out/demo/ (or $1).
# Builds only what the demo runs (lightcap, lightcap-edge); scripts/test.sh builds and runs everything.
set -euo pipefail
cd "$(dirname "$0")/.."
t0=$SECONDS
echo "== demo: packages and build of lightcap and lightcap-edge (scripts/build.sh --programs)"
LIGHTCAP_BUILD_QUIET=1 scripts/build.sh --programs
echo "== demo: built in $((SECONDS - t0)) s; running lightcap demo"
out="${1:-out/demo}"
build-programs/bin/lightcap demo --out "$out"
echo "== edge unit: the cameras libcamera sees on this machine"
build-programs/bin/lightcap-edge --list-cameras 2>/dev/null || true
