# Without WAGGLE_FUZZ: each fuzz target built with replay_main.cc instead of
# libFuzzer, and a ctest test replaying its committed corpus.
foreach(t packet channel scenario sweep record bridge)
  add_executable(fuzz_replay_${t} ${CMAKE_CURRENT_LIST_DIR}/${t}_fuzz.cc ${CMAKE_CURRENT_LIST_DIR}/replay_main.cc)
  target_include_directories(fuzz_replay_${t} PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_compile_definitions(fuzz_replay_${t} PRIVATE WAGGLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  add_test(NAME fuzz_corpus.${t} COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_LIST_DIR}/corpus/${t})
endforeach()
target_link_libraries(fuzz_replay_packet PRIVATE waggle_robots waggle_net waggle_core waggle_options)
target_link_libraries(fuzz_replay_channel PRIVATE waggle_net waggle_core waggle_options)
target_link_libraries(fuzz_replay_scenario PRIVATE waggle_experiment waggle_options)
target_link_libraries(fuzz_replay_sweep PRIVATE waggle_experiment waggle_options)
target_link_libraries(fuzz_replay_record PRIVATE waggle_experiment waggle_options)
target_link_libraries(fuzz_replay_bridge PRIVATE waggle_bridge waggle_net waggle_core waggle_options)
