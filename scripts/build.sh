#!/usr/bin/env bash
# Configures and builds the native tree (build/) with the "native" preset, installing dependencies first.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
cmake --preset native >/dev/null
cmake --build --preset native
