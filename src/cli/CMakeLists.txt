# Every subcommand is its own file and registers itself (see command.h).
file(GLOB WAGGLE_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(waggle ${WAGGLE_CLI_SOURCES})
target_link_libraries(waggle PRIVATE waggle_view waggle_bridge waggle_analysis waggle_experiment waggle_scenario waggle_robots waggle_world waggle_net waggle_core
  Boost::program_options spdlog::spdlog Threads::Threads nlohmann_json::nlohmann_json)
