add_library(waggle_net
  packet.cc
  channel.cc
  channel_parser.cc
  stages/registry.cc
  stages/range.cc
  stages/bernoulli.cc
  stages/gilbert.cc
  stages/logdistance.cc
  stages/corrupt.cc
  stages/duplicate.cc
  stages/delay.cc
  stages/occlude.cc
  stages/collide.cc
  medium.cc
  trace.cc
)
target_include_directories(waggle_net PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(waggle_net PUBLIC waggle_core Eigen3::Eigen PRIVATE PkgConfig::PCAP)
