add_library(waggle_robots
  belief_grid.cc
  comm_policy.cc
  forager.cc
)
target_include_directories(waggle_robots PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(waggle_robots PUBLIC waggle_world waggle_net waggle_core Eigen3::Eigen)
