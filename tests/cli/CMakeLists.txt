# The scenario layer and the command line, end to end: the tests run the real
# `waggle` binary and read what it prints and writes.
waggle_add_test(cli_test
  scenario_test.cc
  cli_test.cc
  sweep_test.cc
  input_test.cc
  output_paths_test.cc
  ${CMAKE_SOURCE_DIR}/src/cli/interrupt.cc
  LIBS waggle_analysis)
add_dependencies(cli_test waggle)
target_compile_definitions(cli_test PRIVATE WAGGLE_BINARY="$<TARGET_FILE:waggle>")

# Every number the README and the committed results' Markdown files quote with
# a source marker (analysis/prose.h) agrees with the file it names.
add_test(NAME prose_numbers_agree_with_results
  COMMAND waggle prose --check ${CMAKE_SOURCE_DIR}/README.md ${CMAKE_SOURCE_DIR}/results)

# waggle view --live's server beside its run (tests/cli/live_test.py): the
# favicon, the live feed's first message with the run's speed, and the run's
# end (the page stays served; Ctrl-C then stops only the server). Skipped
# (exit 77) without python3.
add_test(NAME View.LiveServesTheRunAndOutlivesIt
  COMMAND sh -c "command -v python3 >/dev/null 2>&1 || { echo 'skipped: no python3'; exit 77; }; exec python3 ${CMAKE_CURRENT_SOURCE_DIR}/live_test.py $<TARGET_FILE:waggle> ${CMAKE_SOURCE_DIR}")
set_tests_properties(View.LiveServesTheRunAndOutlivesIt PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 120)
