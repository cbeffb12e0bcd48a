# Finds lightcap's dependencies the ecosystem's way; a missing one stops with the Debian package to install.
include_guard(GLOBAL)
find_package(PkgConfig QUIET)

# lightcap_find(<Package> DEBIAN <deb-package> [find_package args...])
# Calls find_package(<Package> QUIET ...) and, when it is not found, stops with one line naming the Debian package.
macro(lightcap_find package)
  cmake_parse_arguments(_lf "" "DEBIAN" "" ${ARGN})
  find_package(${package} QUIET ${_lf_UNPARSED_ARGUMENTS})
  if(NOT ${package}_FOUND)
    message(FATAL_ERROR "lightcap: dependency ${package} not found: install the Debian package "
                        "'${_lf_DEBIAN}' (apt-get install ${_lf_DEBIAN}), or run scripts/deps.sh")
  endif()
endmacro()

# lightcap_find_pkgconfig(<PREFIX> <module> DEBIAN <deb-package>): pkg-config module as PkgConfig::<PREFIX>.
macro(lightcap_find_pkgconfig prefix module)
  cmake_parse_arguments(_lp "" "DEBIAN" "" ${ARGN})
  if(NOT PKG_CONFIG_FOUND)
    message(FATAL_ERROR "lightcap: pkg-config not found: install the Debian package 'pkg-config'")
  endif()
  pkg_check_modules(${prefix} QUIET IMPORTED_TARGET ${module})
  if(NOT ${prefix}_FOUND)
    message(FATAL_ERROR "lightcap: dependency ${module} (pkg-config) not found: install the Debian package "
                        "'${_lp_DEBIAN}' (apt-get install ${_lp_DEBIAN}), or run scripts/deps.sh")
  endif()
endmacro()

# Everything builds on these (common/, proto/).
lightcap_find(Eigen3 DEBIAN libeigen3-dev 3.3 NO_MODULE)
lightcap_find(Protobuf DEBIAN "libprotobuf-dev protobuf-compiler")
lightcap_find(yaml-cpp DEBIAN libyaml-cpp-dev)
set(_lightcap_opencv_components core imgproc imgcodecs features2d calib3d)
if(LIGHTCAP_BUILD_EDGE)
  list(APPEND _lightcap_opencv_components videoio)  # the edge's V4L2 and video-file sources
endif()
lightcap_find(OpenCV DEBIAN libopencv-dev COMPONENTS ${_lightcap_opencv_components})

if(LIGHTCAP_BUILD_EDGE OR LIGHTCAP_BUILD_HOST OR LIGHTCAP_FUZZ)  # fuzz: serve.json's reader links libzmq
  lightcap_find(cppzmq DEBIAN "cppzmq-dev libzmq3-dev")
endif()
if(LIGHTCAP_BUILD_EDGE)
  lightcap_find_pkgconfig(LIBCAMERA libcamera DEBIAN libcamera-dev)
endif()
if(LIGHTCAP_BUILD_HOST)
  lightcap_find(Ceres DEBIAN libceres-dev)
  lightcap_find_pkgconfig(GPHOTO2 libgphoto2 DEBIAN libgphoto2-dev)
endif()
if(LIGHTCAP_BUILD_TESTS)
  lightcap_find(GTest DEBIAN "libgtest-dev libgmock-dev")
endif()
if(LIGHTCAP_BUILD_BENCH)
  lightcap_find(benchmark DEBIAN libbenchmark-dev)
endif()
