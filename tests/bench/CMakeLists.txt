# One Google Benchmark binary; each layer contributes its own file.
file(GLOB WAGGLE_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cc)
add_executable(waggle_microbench ${WAGGLE_BENCH_SOURCES})
target_link_libraries(waggle_microbench PRIVATE waggle_analysis waggle_experiment waggle_scenario waggle_robots waggle_world waggle_net
  waggle_core benchmark::benchmark benchmark::benchmark_main waggle_options)
target_include_directories(waggle_microbench PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
