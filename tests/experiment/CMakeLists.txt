waggle_add_test(runner_test runner_test.cc LIBS waggle_experiment)
waggle_add_test(output_test output_test.cc LIBS waggle_experiment)
waggle_add_test(journal_test journal_test.cc LIBS waggle_experiment)
waggle_add_test(crowd_test crowd_test.cc LIBS waggle_experiment)
waggle_add_test(record_test record_test.cc LIBS waggle_experiment nlohmann_json::nlohmann_json)
waggle_add_test(threads_test threads_test.cc LIBS waggle_experiment)
waggle_add_test(frame_image_test frame_image_test.cc LIBS waggle_experiment ZLIB::ZLIB)

# The recording format read from its specification alone (recording.h) by
# tests/experiment/read_recording.py, against waggle's own reader and the
# run's summary. Skipped (exit 77) without python3.
if(TARGET waggle)
  add_test(NAME Recording.SpecificationReaderMatchesWaggle
    COMMAND sh -c "command -v python3 >/dev/null 2>&1 || { echo 'skipped: no python3'; exit 77; }; exec python3 ${CMAKE_CURRENT_SOURCE_DIR}/read_recording.py $<TARGET_FILE:waggle> ${CMAKE_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/read_recording"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(Recording.SpecificationReaderMatchesWaggle PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
endif()
