#!/usr/bin/env bash
# Installs what the aarch64 cross build of the edge needs on Debian 12 x86-64 (root, or sudo available):
#   1. host packages: the cross compiler (crossbuild-essential-arm64), qemu-user, mmdebstrap, cmake, ninja, protoc;
#   2. an arm64 Debian 12 sysroot with the edge's -dev packages, made by mmdebstrap (no maintainer scripts run),
#      in $LIGHTCAP_AARCH64_SYSROOT (default /opt/lightcap/sysroot-aarch64-bookworm).
# Idempotent: does nothing (no apt-get, no download) when the packages are installed and the sysroot's stamp matches
# the package list below. The host's own packages are never replaced: no dpkg --add-architecture, every apt-get
# install with --no-remove. Why a sysroot and not multiarch (:arm64 packages next to the amd64 ones): docs/building.md.
# Environment: LIGHTCAP_AARCH64_SYSROOT (where), LIGHTCAP_DEBIAN_MIRROR (default http://deb.debian.org).
set -euo pipefail

sysroot=${LIGHTCAP_AARCH64_SYSROOT:-/opt/lightcap/sysroot-aarch64-bookworm}
mirror=${LIGHTCAP_DEBIAN_MIRROR:-http://deb.debian.org}
host_packages=(crossbuild-essential-arm64 qemu-user mmdebstrap cmake ninja-build pkgconf protobuf-compiler)
# What the edge build (common + proto + edge + tests) links against, for arm64. protoc stays the host's.
sysroot_packages=(
  libc6-dev libstdc++-12-dev libeigen3-dev libprotobuf-dev libyaml-cpp-dev libopencv-dev
  libzmq3-dev cppzmq-dev libcamera-dev libgtest-dev libgmock-dev
)
suites=(bookworm bookworm-updates bookworm-security)
stamp_text="lightcap aarch64 sysroot v1: ${suites[*]}: ${sysroot_packages[*]}"

host_arch=$(dpkg --print-architecture)
installed() {  # qualified names only: a bare Multi-Arch: same name may answer for another architecture
  local q
  for q in "$1:$host_arch" "$1:all"; do
    [[ "$(dpkg-query -W -f='${Status}' "$q" 2>/dev/null || true)" == "install ok installed" ]] && return 0
  done
  return 1
}
missing=()
for p in "${host_packages[@]}"; do installed "$p" || missing+=("$p"); done
sysroot_ok=0
[[ -f "$sysroot/.lightcap-sysroot" && "$(cat "$sysroot/.lightcap-sysroot")" == "$stamp_text" ]] && sysroot_ok=1

if ((${#missing[@]} == 0 && sysroot_ok)); then
  echo "deps-aarch64: ${#host_packages[@]} host packages present; sysroot $sysroot up to date"
  exit 0
fi

SUDO=
[[ $(id -u) -eq 0 ]] || SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
start=$SECONDS

if ((${#missing[@]})); then
  echo "deps-aarch64: installing ${#missing[@]} host packages: ${missing[*]}"
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -q -o Dpkg::Options::=--force-confold -o Dpkg::Options::=--force-confdef \
    --no-remove --no-install-recommends "${missing[@]}" >/dev/null
fi

if ((!sysroot_ok)); then
  echo "deps-aarch64: making the arm64 sysroot $sysroot with mmdebstrap (${#sysroot_packages[@]} packages + deps)"
  new="$sysroot.new"
  $SUDO rm -rf "$new"
  $SUDO mkdir -p "$(dirname "$sysroot")"
  includes=$(IFS=,; echo "${sysroot_packages[*]}")
  $SUDO mmdebstrap --quiet --mode=root --arch=arm64 --variant=extract --format=directory --include="$includes" \
    bookworm "$new" \
    "deb $mirror/debian bookworm main" \
    "deb $mirror/debian bookworm-updates main" \
    "deb $mirror/debian-security bookworm-security main"
  # The extract variant unpacks without running maintainer scripts. Fix what that leaves:
  # 1. absolute symlinks (libz.so -> /lib/...) would point into the host: make them relative inside the sysroot;
  $SUDO find "$new" -path "$new/dev" -prune -o -type l -lname '/*' -print0 |
    while IFS= read -r -d '' link; do
      $SUDO ln -sfnr "$new$(readlink "$link")" "$link"
    done
  # 2. update-alternatives never ran: create the library alternatives (libblas.so.3, liblapack.so.3, ...) that the
  #    runtime packages register from their private folders.
  for d in blas lapack openblas-pthread atlas; do
    for f in "$new"/usr/lib/aarch64-linux-gnu/"$d"/lib*.so.[0-9]; do
      [[ -e "$f" ]] || continue
      target="$new/usr/lib/aarch64-linux-gnu/$(basename "$f")"
      [[ -e "$target" ]] || $SUDO ln -sfnr "$f" "$target"
    done
  done
  # Cached packages are not needed (mmdebstrap removes them by default; make sure).
  $SUDO rm -rf "$new/var/cache/apt/archives/"*.deb
  echo "$stamp_text" | $SUDO tee "$new/.lightcap-sysroot" >/dev/null
  if [[ -e "$sysroot" ]]; then
    $SUDO rm -rf "$sysroot.old"
    $SUDO mv "$sysroot" "$sysroot.old"
  fi
  $SUDO mv "$new" "$sysroot"
  $SUDO rm -rf "$sysroot.old"
  echo "deps-aarch64: sysroot ready ($(du -sh "$sysroot" | cut -f1))"
fi
echo "deps-aarch64: done in $((SECONDS - start)) s"
