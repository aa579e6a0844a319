# libFuzzer targets (clang only): configure with CC=clang CXX=clang++ and
# -DWAGGLE_FUZZ=ON; `bash waggle.sh fuzz` does this in build-fuzz and runs them.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "WAGGLE_FUZZ needs clang (libFuzzer); configure with CXX=clang++")
endif()

# waggle_add_fuzzer(NAME source LIBS lib...): one libFuzzer binary.
function(waggle_add_fuzzer name source)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} waggle_options)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE WAGGLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endfunction()

waggle_add_fuzzer(fuzz_packet packet_fuzz.cc LIBS waggle_robots waggle_net waggle_core)
waggle_add_fuzzer(fuzz_channel channel_fuzz.cc LIBS waggle_net waggle_core)
waggle_add_fuzzer(fuzz_scenario scenario_fuzz.cc LIBS waggle_scenario)
waggle_add_fuzzer(fuzz_sweep sweep_fuzz.cc LIBS waggle_scenario)
waggle_add_fuzzer(fuzz_record record_fuzz.cc LIBS waggle_experiment)
waggle_add_fuzzer(fuzz_bridge bridge_fuzz.cc LIBS waggle_bridge waggle_net waggle_core)
waggle_add_fuzzer(fuzz_bookkeeping bookkeeping_fuzz.cc LIBS waggle_analysis)
add_custom_target(waggle_fuzzers DEPENDS fuzz_packet fuzz_channel fuzz_scenario fuzz_sweep fuzz_record fuzz_bridge fuzz_bookkeeping)
