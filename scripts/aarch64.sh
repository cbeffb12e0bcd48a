#!/usr/bin/env bash
# Cross-builds the edge for aarch64 (build-aarch64/, preset "aarch64") and runs its tests under qemu-user.
# Installs what is missing first (scripts/deps-aarch64.sh; Debian 12 x86-64, root or sudo). Exits non-zero on any
# failure. ccache is used when installed (cmake/LightcapHelpers.cmake). Extra arguments go to ctest (e.g. -R Envelope).
# Usage: scripts/aarch64.sh [ctest args...]
set -euo pipefail
cd "$(dirname "$0")/.."

step() { printf '\naarch64: == %s\n' "$*"; }
t0=$SECONDS

step "dependencies (scripts/deps-aarch64.sh)"
scripts/deps-aarch64.sh

# Paths under the checkout hash relative in ccache, so a fresh clone elsewhere (CI) reuses the cache.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$PWD}"
export CCACHE_NOHASHDIR="${CCACHE_NOHASHDIR:-1}"  # see scripts/build.sh

step "configure (cmake --preset aarch64)"
cmake --preset aarch64 >/dev/null
command -v ccache >/dev/null && echo "aarch64: ccache: $(command -v ccache)"

step "build (cmake --build --preset aarch64)"
t=$SECONDS
cmake --build --preset aarch64
echo "aarch64: build took $((SECONDS - t)) s"

step "check the binaries are aarch64"
shopt -s nullglob
bins=(build-aarch64/bin/* build-aarch64/tests/*_test)
if ((${#bins[@]} == 0)); then
  echo "aarch64: no executables in build-aarch64/bin or build-aarch64/tests" >&2
  exit 1
fi
for b in "${bins[@]}"; do
  [[ -f "$b" && -x "$b" ]] || continue
  machine=$(aarch64-linux-gnu-readelf -h "$b" | sed -n 's/^ *Machine: *//p')
  if [[ "$machine" != "AArch64" ]]; then
    echo "aarch64: $b is not an aarch64 executable (Machine: ${machine:-not ELF})" >&2
    exit 1
  fi
done
echo "aarch64: ${#bins[@]} executables, all ELF AArch64"

# qemu runs the arm64 binaries with the sysroot's loader and libraries, like ctest does (the toolchain's emulator).
# A hung qemu ignores SIGTERM, hence SIGKILL on timeout.
sysroot=$(sed -n 's/^LIGHTCAP_AARCH64_SYSROOT:PATH=//p' build-aarch64/CMakeCache.txt)
[[ -n "$sysroot" ]] || { echo "aarch64: no LIGHTCAP_AARCH64_SYSROOT in build-aarch64/CMakeCache.txt" >&2; exit 1; }
qemu=(qemu-aarch64 -L "$sysroot")
run_qemu() { timeout -s KILL 120 "${qemu[@]}" "$@"; }

step "lightcap-edge under qemu-aarch64"
edge=build-aarch64/bin/lightcap-edge
version=$(run_qemu "$edge" --version)
echo "  --version      -> $version"
[[ "$version" == "lightcap-edge "* ]] || { echo "aarch64: unexpected --version output" >&2; exit 1; }
# libcamera logs to stderr (e.g. "No IPA found" without libcamera-ipa); the answer is the stdout line.
cameras=$(run_qemu "$edge" --list-cameras 2>/dev/null) || {
  echo "aarch64: lightcap-edge --list-cameras failed under qemu (exit $?)" >&2
  exit 1
}
echo "  --list-cameras -> $cameras"
[[ -n "$cameras" ]] || { echo "aarch64: --list-cameras printed nothing" >&2; exit 1; }

step "tests under qemu (ctest --preset aarch64)"
t=$SECONDS
ctest --preset aarch64 "$@"
echo "aarch64: tests took $((SECONDS - t)) s"

echo
echo "aarch64: OK in $((SECONDS - t0)) s"
