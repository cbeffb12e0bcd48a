# Cross build for aarch64 (Raspberry Pi class boards, Debian 12 arm64) on Debian 12 x86-64, against an arm64 Debian
# sysroot made by scripts/deps-aarch64.sh (mmdebstrap); test binaries run under qemu-user. Used by the "aarch64"
# preset:  scripts/aarch64.sh   (or: cmake --preset aarch64 && cmake --build --preset aarch64 && ctest --preset aarch64)
# Edge-only (LIGHTCAP_BUILD_HOST=OFF). Why a sysroot rather than multiarch packages: docs/building.md.
set(CMAKE_SYSTEM_NAME Linux)
set(CMAKE_SYSTEM_PROCESSOR aarch64)
set(LIGHTCAP_CROSS_TRIPLET aarch64-linux-gnu)

# The sysroot: $LIGHTCAP_AARCH64_SYSROOT at first configure, else the default of scripts/deps-aarch64.sh.
if(NOT LIGHTCAP_AARCH64_SYSROOT)
  if(DEFINED ENV{LIGHTCAP_AARCH64_SYSROOT} AND NOT "$ENV{LIGHTCAP_AARCH64_SYSROOT}" STREQUAL "")
    set(LIGHTCAP_AARCH64_SYSROOT "$ENV{LIGHTCAP_AARCH64_SYSROOT}")
  else()
    set(LIGHTCAP_AARCH64_SYSROOT /opt/lightcap/sysroot-aarch64-bookworm)
  endif()
endif()
set(LIGHTCAP_AARCH64_SYSROOT "${LIGHTCAP_AARCH64_SYSROOT}" CACHE PATH "arm64 Debian sysroot (scripts/deps-aarch64.sh)")
list(APPEND CMAKE_TRY_COMPILE_PLATFORM_VARIABLES LIGHTCAP_AARCH64_SYSROOT)
if(NOT EXISTS "${LIGHTCAP_AARCH64_SYSROOT}/.lightcap-sysroot")
  message(FATAL_ERROR "lightcap: no arm64 sysroot at ${LIGHTCAP_AARCH64_SYSROOT}: run scripts/deps-aarch64.sh "
                      "(or set LIGHTCAP_AARCH64_SYSROOT to the one it made)")
endif()
find_program(LIGHTCAP_CROSS_CXX NAMES ${LIGHTCAP_CROSS_TRIPLET}-g++)
find_program(LIGHTCAP_QEMU_AARCH64 NAMES qemu-aarch64 qemu-aarch64-static)
if(NOT LIGHTCAP_CROSS_CXX OR NOT LIGHTCAP_QEMU_AARCH64)
  message(FATAL_ERROR "lightcap: ${LIGHTCAP_CROSS_TRIPLET}-g++ or qemu-aarch64 not found: install the Debian packages "
                      "'crossbuild-essential-arm64 qemu-user', or run scripts/deps-aarch64.sh")
endif()

set(CMAKE_C_COMPILER ${LIGHTCAP_CROSS_TRIPLET}-gcc)
set(CMAKE_CXX_COMPILER ${LIGHTCAP_CROSS_TRIPLET}-g++)
# --sysroot for compiling and linking, and the root every find_* is re-rooted in: headers, libraries and CMake
# package configs (OpenCV, yaml-cpp, GTest, cppzmq, Eigen3) all come from the sysroot, never from the host.
set(CMAKE_SYSROOT "${LIGHTCAP_AARCH64_SYSROOT}")
set(CMAKE_FIND_ROOT_PATH_MODE_PROGRAM NEVER)
set(CMAKE_FIND_ROOT_PATH_MODE_LIBRARY ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_INCLUDE ONLY)
set(CMAKE_FIND_ROOT_PATH_MODE_PACKAGE ONLY)

# pkg-config (libcamera, libzmq): the host's pkgconf reading only the sysroot's .pc files, paths prefixed with it.
set(PKG_CONFIG_EXECUTABLE /usr/bin/pkg-config CACHE FILEPATH "pkg-config (reads the sysroot's .pc files)")
set(ENV{PKG_CONFIG_SYSROOT_DIR} "${CMAKE_SYSROOT}")
set(ENV{PKG_CONFIG_LIBDIR}
    "${CMAKE_SYSROOT}/usr/lib/${LIGHTCAP_CROSS_TRIPLET}/pkgconfig:${CMAKE_SYSROOT}/usr/share/pkgconfig")
set(ENV{PKG_CONFIG_PATH} "")

# protoc runs at build time, so it is the host's; same Debian release as the sysroot's libprotobuf (3.21.12).
set(Protobuf_PROTOC_EXECUTABLE /usr/bin/protoc CACHE FILEPATH "host protoc")

# Test binaries (gtest_discover_tests' listing after each link, ctest) run through qemu with the sysroot as the
# library prefix: the arm64 loader and every library come from it (a file absent there is looked up on the host).
# Never combine -L /usr/aarch64-linux-gnu with multiarch libraries in /: it hangs in pthread_create (docs/building.md).
set(CMAKE_CROSSCOMPILING_EMULATOR "${LIGHTCAP_QEMU_AARCH64};-L;${CMAKE_SYSROOT}")
