lightcap_add_test(common_base_test SOURCES error_test.cc log_test.cc DEPS lightcap::common)
