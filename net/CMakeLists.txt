# A channel stage is one file in stages/ (and a line in stages/list.h).
file(GLOB waggle_stages CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stages/*.cc)
add_library(waggle_net
  frame.cc
  channel.cc
  channel_parser.cc
  ${waggle_stages}
  medium.cc
  medium_counters.cc
  medium_delivery.cc
  trace.cc
)
target_include_directories(waggle_net PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(waggle_net PUBLIC waggle_core PRIVATE PkgConfig::PCAP)
add_subdirectory(bridge)
