# A block distribution is one file in distributions/ (and a line in distributions/list.h).
file(GLOB waggle_distributions CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/distributions/*.cc)
add_library(waggle_world
  grid.cc
  arena.cc
  swarm.cc
  footbot_physics.cc
  footbot_proximity.cc
  ${waggle_distributions}
)
target_include_directories(waggle_world PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(waggle_world PUBLIC waggle_core PRIVATE ${CHIPMUNK_LIBRARY})
target_include_directories(waggle_world PRIVATE ${CHIPMUNK_INCLUDE_DIR})
