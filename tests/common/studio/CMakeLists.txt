# Tests of common/studio: types and rules, studio.yaml reading/writing, the example and broken examples in docs/.
lightcap_add_test(common_studio_test
  SOURCES studio_test.cc studio_yaml_test.cc
  DEPS lightcap::common)
