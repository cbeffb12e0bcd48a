lightcap_add_test(common_wire_test SOURCES envelope_test.cc record_log_test.cc record_log_damage_test.cc
                  DEPS lightcap::common)
