# Tests of common/net: CURVE key files, and the ZAP handler in real CURVE handshakes over tcp://127.0.0.1 (also
# under qemu in the aarch64 build).
lightcap_add_test(common_net_test SOURCES curve_test.cc zap_test.cc DEPS lightcap::net)
