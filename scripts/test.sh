#!/usr/bin/env bash
# The README's test command: installs what is missing, builds the native tree and runs every test with ctest.
# LIGHTCAP_DATA_DIR points at the shared real data (default ../shared/data); tests that need it skip visibly.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
ctest --preset native "$@"
