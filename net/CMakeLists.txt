add_library(waggle_net
  packet.cc
  channel.cc
  medium.cc
  trace.cc
)
target_include_directories(waggle_net PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(waggle_net PUBLIC waggle_core Eigen3::Eigen PRIVATE PkgConfig::PCAP)
