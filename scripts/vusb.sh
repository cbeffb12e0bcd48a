#!/usr/bin/env bash
# Builds libgphoto2's virtual USB camera (the `vusb` port library: a virtual Nikon D750 that the installed `ptp2`
# camlib drives through the real PTP code) from Debian's libgphoto2 source package, for the camera tests
# (tests/host/probe/gphoto_camera_test.cc; docs/capture.md "Tests"). Idempotent: does nothing when it is built for
# this libgphoto2 version and folder. Needs root or sudo the first time (a deb-src entry, libltdl-dev, dpkg-dev).
#
# Usage: scripts/vusb.sh [DIR]     (default build/vusb)
# Result: DIR/iolibs/vusb.so (use with IOLIBS=DIR/iolibs, port usb:001,001 or vusb:) and DIR/vcamera/DCIM/100NIKON,
#         the virtual card: the path is compiled into vusb.so (vcameradir), so moving DIR means building again.
#         The tests put JPEGs there before they open the camera (a capture duplicates one of them).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=$(realpath -m "${1:-build/vusb}")
version=$(dpkg-query -W -f='${Version}' libgphoto2-dev 2>/dev/null || true)
if [[ -z "$version" ]]; then
  echo "vusb: libgphoto2-dev is not installed (run scripts/deps.sh first)" >&2
  exit 1
fi
stamp="libgphoto2 $version vcameradir=$dir/vcamera"
if [[ -f "$dir/iolibs/vusb.so" && "$(cat "$dir/stamp" 2>/dev/null)" == "$stamp" ]]; then
  echo "vusb: built ($stamp)"
  exit 0
fi

SUDO=
[[ $(id -u) -ne 0 ]] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
# Build needs: libltdl-dev (configure), dpkg-dev (dpkg-source, for apt-get source), libexif-dev (vcamera).
need=()
for p in libltdl-dev dpkg-dev libexif-dev make gcc; do
  [[ "$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)" == "install ok installed" ]] || need+=("$p")
done
# apt-get source needs a deb-src entry for the Debian suite the binary came from.
if ! apt-get source --print-uris -qq libgphoto2 >/dev/null 2>&1; then
  . /etc/os-release
  echo "vusb: adding a deb-src entry for Debian $VERSION_CODENAME (/etc/apt/sources.list.d/lightcap-deb-src.sources)"
  $SUDO tee /etc/apt/sources.list.d/lightcap-deb-src.sources >/dev/null <<EOF
Types: deb-src
URIs: http://deb.debian.org/debian
Suites: $VERSION_CODENAME
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
EOF
  $SUDO apt-get update -qq
elif ((${#need[@]} > 0)); then
  $SUDO apt-get update -qq
fi
if ((${#need[@]} > 0)); then
  echo "vusb: installing ${need[*]}"
  $SUDO apt-get install -y -qq --no-remove --no-install-recommends "${need[@]}"
fi

rm -rf "$dir/src" "$dir/iolibs" "$dir/stamp"
mkdir -p "$dir/src" "$dir/iolibs" "$dir/vcamera/DCIM/100NIKON"
echo "vusb: fetching the libgphoto2 $version source package"
(cd "$dir/src" && apt-get source -qq --download-only "libgphoto2=$version" 2>&1 | grep -v '^W: Download is performed unsandboxed' || true)
dsc=$(ls "$dir/src"/libgphoto2_*.dsc)
dpkg-source --no-check -x "$dsc" "$dir/src/libgphoto2" >/dev/null
echo "vusb: building the vusb port library (about 30 s)"
cd "$dir/src/libgphoto2/libgphoto2_port"
./configure --enable-vusb --disable-nls --disable-static -q >"$dir/src/configure.log" 2>&1 ||
  { echo "vusb: configure failed; see $dir/src/configure.log" >&2; exit 1; }
# Linked against the installed libgphoto2_port (the ABI the installed ptp2 camlib uses), not the tree's copy.
make -j2 vcameradir="$dir/vcamera" iolib_libadd=-lgphoto2_port vusb.la >"$dir/src/make.log" 2>&1 ||
  { echo "vusb: make failed; see $dir/src/make.log" >&2; exit 1; }
cp .libs/vusb.so "$dir/iolibs/vusb.so"
echo "$stamp" >"$dir/stamp"
echo "vusb: built $dir/iolibs/vusb.so (virtual card $dir/vcamera)"
