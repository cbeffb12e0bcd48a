# Unit tests of common/geometry. The Jet tests need Ceres headers and so live in their own binary, built only
# where Ceres is found (not in the aarch64 edge build).
lightcap_add_test(common_geometry_test SOURCES rotation_test.cc rigid3_test.cc DEPS lightcap::common)
if(TARGET Ceres::ceres)
  lightcap_add_test(common_geometry_jet_test SOURCES rotation_jet_test.cc DEPS lightcap::common Ceres::ceres)
endif()
