#!/usr/bin/env bash
# Configures and builds the native tree (build/) with the "native" preset, installing dependencies first.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/deps.sh
# Paths under the checkout hash relative in ccache, so a fresh clone elsewhere (CI) reuses the cache.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
cmake --preset native >/dev/null
cmake --build --preset native
