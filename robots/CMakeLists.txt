# A controller is one file in controllers/ (and a line in controllers/list.h).
file(GLOB waggle_controllers CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/controllers/*.cc)
add_library(waggle_robots
  belief_grid.cc
  message.cc
  comm_policy.cc
  forager.cc
  ${waggle_controllers}
)
target_include_directories(waggle_robots PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(waggle_robots PUBLIC waggle_world waggle_net waggle_core PRIVATE Eigen3::Eigen)
