waggle_add_test(waggle_net_test
  packet_test.cc
  channel_test.cc
  medium_test.cc
  trace_test.cc
  LIBS waggle_net waggle_core PkgConfig::PCAP)
