file(GLOB WAGGLE_EXPERIMENT_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_library(waggle_experiment ${WAGGLE_EXPERIMENT_SOURCES})
target_include_directories(waggle_experiment PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(waggle_experiment PUBLIC waggle_scenario waggle_robots waggle_world waggle_net waggle_core
  Boost::program_options spdlog::spdlog Threads::Threads PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
