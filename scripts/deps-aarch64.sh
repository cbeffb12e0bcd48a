#!/usr/bin/env bash
# Installs what the aarch64 cross build of the edge needs on Debian 12 (x86-64): the cross compiler, qemu-user, the
# host-side tools/headers, and the arm64 libraries side by side with the amd64 ones (Debian multiarch).
# Idempotent: does nothing (no apt-get at all) when every package is already installed.
# Usage: scripts/deps-aarch64.sh        (as root, or with sudo available)
#
# Never installed as :arm64, because apt would have to remove the amd64 package of the same name (not Multi-Arch:
# same): libopencv-dev, libopencv-{calib3d,features2d,highgui,imgcodecs,videoio}-dev, libyaml-cpp-dev, libceres-dev,
# protobuf-compiler. Their arm64 runtime libraries are installed instead; headers come from the amd64 -dev packages
# (identical on both architectures) and toolchains/aarch64-linux-gnu/ supplies the CMake package files.
# Every apt-get install uses --no-remove: apt fails (and says why) rather than remove anything.
set -euo pipefail

# Host (amd64) side: compiler driver, build tools, protoc (must be the host's), arch-independent or header-only bits.
host_packages=(
  crossbuild-essential-arm64 qemu-user cmake ninja-build pkgconf protobuf-compiler libeigen3-dev
  libyaml-cpp-dev
  libopencv-core-dev libopencv-imgproc-dev libopencv-calib3d-dev libopencv-features2d-dev
  libopencv-imgcodecs-dev libopencv-videoio-dev
)
# arm64 side: -dev packages that are Multi-Arch: same, and runtime libraries where the -dev package is not.
arm64_packages=(
  pkgconf libc6-dev
  libzmq3-dev cppzmq-dev libprotobuf-dev libcamera-dev libgtest-dev libgmock-dev libyaml-cpp0.7
  libopencv-core-dev libopencv-imgproc-dev libopencv-flann-dev libopencv-ml-dev libopencv-video-dev
  libopencv-photo-dev libopencv-dnn-dev
  libopencv-calib3d406 libopencv-features2d406 libopencv-imgcodecs406 libopencv-videoio406
)

installed() { [[ "$(dpkg-query -W -f='${Status}' "$1" 2>/dev/null || true)" == "install ok installed" ]]; }

missing_host=() missing_arm64=()
for p in "${host_packages[@]}"; do installed "$p" || missing_host+=("$p"); done
have_arch=0
dpkg --print-foreign-architectures | grep -qx arm64 && have_arch=1
for p in "${arm64_packages[@]}"; do installed "$p:arm64" || missing_arm64+=("$p:arm64"); done

if ((${#missing_host[@]} == 0 && ${#missing_arm64[@]} == 0 && have_arch)); then
  echo "deps-aarch64: all $((${#host_packages[@]} + ${#arm64_packages[@]})) packages present (host + arm64)"
  exit 0
fi

SUDO=
[[ $(id -u) -eq 0 ]] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
apt_opts=(-y -q -o Dpkg::Options::=--force-confold -o Dpkg::Options::=--force-confdef -o Dpkg::Use-Pty=0)
start=$SECONDS

if ((${#missing_host[@]})); then
  echo "deps-aarch64: installing ${#missing_host[@]} host packages: ${missing_host[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install "${apt_opts[@]}" --no-remove --no-install-recommends "${missing_host[@]}" >/dev/null
fi

if ((!have_arch)); then
  echo "deps-aarch64: dpkg --add-architecture arm64"
  $SUDO dpkg --add-architecture arm64
fi

if ((${#missing_arm64[@]})); then
  $SUDO apt-get update -qq
  # arm64 and amd64 copies of a Multi-Arch: same library must have the same version: bring amd64 up to date first.
  n=$(apt-get -s upgrade 2>/dev/null | grep -c '^Inst ' || true)
  if ((n > 0)); then
    echo "deps-aarch64: apt-get upgrade ($n amd64 packages; arm64 copies must match their versions)"
    $SUDO apt-get upgrade "${apt_opts[@]}" --no-remove >/dev/null
  fi
  echo "deps-aarch64: installing ${#missing_arm64[@]} arm64 packages: ${missing_arm64[*]}"
  $SUDO apt-get install "${apt_opts[@]}" --no-remove --no-install-recommends "${missing_arm64[@]}" >/dev/null
fi
echo "deps-aarch64: done in $((SECONDS - start)) s"
