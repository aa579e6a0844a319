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
