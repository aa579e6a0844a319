file(GLOB WAGGLE_ANALYSIS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(waggle_analysis ${WAGGLE_ANALYSIS_SOURCES})
target_include_directories(waggle_analysis PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(waggle_analysis PUBLIC waggle_experiment waggle_scenario waggle_core
  PRIVATE nlohmann_json::nlohmann_json)
