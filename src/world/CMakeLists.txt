add_library(waggle_world
  grid.cc
  arena.cc
  swarm.cc
)
target_include_directories(waggle_world PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(waggle_world PUBLIC waggle_core Eigen3::Eigen)
