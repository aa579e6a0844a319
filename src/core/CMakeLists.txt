add_library(waggle_core
  time.cc
  simulator.cc
  rng.cc
  stats.cc
  number.cc
  text.cc
  parallel.cc
  fmath.cc
  partial_files.cc
)
target_include_directories(waggle_core PUBLIC ${CMAKE_SOURCE_DIR}/src ${CMAKE_BINARY_DIR}/generated ${PCG_INCLUDE_DIR})
target_link_libraries(waggle_core PUBLIC waggle_options Threads::Threads)
add_dependencies(waggle_core waggle_version)
