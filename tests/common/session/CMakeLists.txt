# Tests of common/session: session folder paths and files, the session log reader/writer, truth round trips.
lightcap_add_test(common_session_test
  SOURCES session_folder_test.cc session_log_test.cc probe_files_test.cc truth_test.cc handeye_files_test.cc
  DEPS lightcap::common)
