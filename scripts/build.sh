#!/usr/bin/env bash
# Configures and builds with a CMake preset, installing dependencies first.
# Usage: scripts/build.sh                 everything into build/ ("native" preset): programs, tests, benchmarks
#        scripts/build.sh --programs      only lightcap and lightcap-edge into build-programs/ ("programs" preset:
#                                         -O2 like native, no debug info, no tests): what scripts/demo.sh runs
# LIGHTCAP_BUILD_QUIET=1 prints one progress line per tenth of the build instead of every step.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=native
if [[ "${1:-}" == "--programs" ]]; then
  scripts/deps.sh demo
  preset=programs
else
  scripts/deps.sh
fi
# Paths under the checkout hash relative in ccache, so a fresh clone elsewhere (CI) reuses the cache. With -g ccache
# also hashes the build directory unless told not to (measured: 2 hits of 448 from a second clone without it).
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"
cmake --preset "$preset" >/dev/null
if [[ "${LIGHTCAP_BUILD_QUIET:-0}" == "1" ]]; then
  # Ninja prints "[k/N] ..." per step; keep the first, every tenth of N and any line that is not a step (errors).
  set -o pipefail
  cmake --build --preset "$preset" | awk '
    /^\[[0-9]+\/[0-9]+\]/ { split(substr($1, 2), kn, "/"); k = kn[1] + 0; n = kn[2] + 0
                            step = int(n / 10); if (step < 1) step = 1
                            if (k == 1 || k == n || k % step == 0) { printf "build: %d of %d steps\n", k, n; fflush() }
                            next }
    { print; fflush() }'
else
  cmake --build --preset "$preset"
fi
