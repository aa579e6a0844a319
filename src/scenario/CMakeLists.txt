file(GLOB WAGGLE_SCENARIO_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(waggle_scenario ${WAGGLE_SCENARIO_SOURCES})
target_include_directories(waggle_scenario PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(waggle_scenario PUBLIC waggle_robots waggle_world waggle_net waggle_core
  Boost::program_options)
