#!/usr/bin/env bash
# The README's main command: installs what is missing, builds, and runs lightcap's main job.
#
# Today that is: simulate the default studio (sim/scenarios/default.yaml: 6 witness cameras, a principal camera,
# 4 spot lamps, 30 probe positions) into a session folder with ground truth, check the studio description the
# host sees, summarise the recorded feature log, calibrate every witness and the principal camera from it (one
# bundle adjustment), calibrate the rig → probe-camera transform (hand-eye), register every probe capture, estimate
# every light from the probes' blobs (features level) and print them against the truth, and probe libcamera through
# the edge daemon. This becomes `lightcap demo` (issue 8): real edge processes streaming over tcp://127.0.0.1, then
# calibrate → handeye → register → estimate → export.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh >/dev/null
out="${1:-out/demo}"
mkdir -p "$out"
lightcap=build/bin/lightcap
echo "== $($lightcap version): simulated studio (features level) → $out/session"
$lightcap simulate sim/scenarios/default.yaml --out "$out/session" --force
echo "== the studio description the host starts from"
$lightcap check "$out/session/studio.yaml"
echo "== the recorded feature log"
$lightcap log dump "$out/session/log/features.lclog" --limit 5
echo "== calibration: all witness cameras and the principal camera, one bundle adjustment"
$lightcap calibrate "$out/session"
echo "== hand-eye: the rig → probe-camera transform from the probe's views of the standing pattern"
$lightcap handeye "$out/session"
echo "== registration: the probe camera's pose at every probe capture, from the rig markers"
$lightcap register "$out/session"
echo "== lights: blobs matched across the registered probes, triangulated, direction and fall-off fitted"
$lightcap estimate "$out/session"
echo "== the lights against the simulator's truth (the paper's table)"
$lightcap compare "$out/session"
echo "== exports: glTF (KHR_lights_punctual), USD, IES, JSON for artists' tools"
$lightcap export "$out/session"
echo "== report: one self-contained HTML page (calibration, plan views, fall-off fits, the paper's table, floor illuminance)"
$lightcap report "$out/session"
echo "== edge unit: libcamera"
build/bin/lightcap-edge --list-cameras 2>/dev/null
echo "== outputs: $out/session; calibration, hand-eye, probe poses, lights.json, the exports (lights.gltf, lights.usda, ies/) and report.html in $out/session/out/ (truth in $out/session/truth/truth.yaml)"
