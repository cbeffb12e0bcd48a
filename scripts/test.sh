#!/usr/bin/env bash
# The README's test command: installs what is missing, builds the native tree and runs every test with ctest.
# The export tests also need Node tools (scripts/npm-tools.sh, from the npm registry).
# LIGHTCAP_DATA_DIR points at the shared real data (default ../shared/data); tests that need it skip visibly.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
scripts/npm-tools.sh build/npm-tools  # the export tests' glTF validator and three.js
scripts/vusb.sh build/vusb  # libgphoto2's virtual camera for the probe camera tests (docs/capture.md "Tests")
ctest --preset native "$@"
