# Tests of host/register: the simulated studio against its truth (true and calibrated witnesses, σ consistency),
# robustness (occlusion, a missing camera, ghosts, a moving rig, one camera), the probe-pose composition.
lightcap_add_test(host_register_test
  SOURCES sim_session.cc sim_registration_test.cc robustness_test.cc probe_pose_test.cc hand_eye_test.cc
  DEPS lightcap::host lightcap::sim)
