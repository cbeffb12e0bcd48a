#!/usr/bin/env bash
# Installs the Debian 12 packages lightcap needs natively; does nothing when they are all present (idempotent).
# Usage: scripts/deps.sh            (build + test + bench dependencies of the native build)
#        scripts/deps.sh demo       (only what lightcap and lightcap-edge build with: scripts/demo.sh)
#        scripts/deps.sh fuzz       (the default set plus clang and libFuzzer, for scripts/fuzz.sh)
set -euo pipefail

# What the programs build with (the demo needs only these).
packages=(
  g++ cmake ninja-build pkg-config ccache
  libeigen3-dev libopencv-dev libceres-dev libprotobuf-dev protobuf-compiler
  libzmq3-dev cppzmq-dev libcamera-dev libgphoto2-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libtinygltf-dev
)
if [[ "${1:-}" != "demo" ]]; then  # the tests and benchmarks, the browser the report test opens,
  packages+=(libgtest-dev libgmock-dev libbenchmark-dev chromium)
  packages+=(blender python3-numpy)  # and lightcap render-check and its tests (Blender's glTF importer needs numpy)
fi
if [[ "${1:-}" == "fuzz" ]]; then
  packages+=(clang-14 libclang-rt-14-dev)  # libclang-rt-14-dev holds libclang_rt.fuzzer and the sanitizer runtimes
fi

missing=()
for p in "${packages[@]}"; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  [[ "$status" == "install ok installed" ]] || missing+=("$p")
done

if ((${#missing[@]} == 0)); then
  echo "deps: all ${#packages[@]} Debian packages present"
  exit 0
fi

if [[ $(id -u) -ne 0 ]]; then
  SUDO=sudo
else
  SUDO=
fi
echo "deps: installing ${#missing[@]} missing Debian packages (a few minutes on a new machine): ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
# --no-remove: never let apt remove a package to satisfy another (it fails instead, and says why).
$SUDO apt-get install -y -qq --no-remove --no-install-recommends "${missing[@]}"
echo "deps: done"
