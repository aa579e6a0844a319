# Writes the version header with the source tree's current git commit. Run at
# build time by the waggle_version target (see the top-level CMakeLists.txt),
# so `waggle --version` and run summaries never report a stale commit. A tree
# with uncommitted changes to tracked files is marked "-dirty". configure_file
# rewrites the header only when its text changes, so nothing recompiles
# unless the commit did.
#
# Inputs: SOURCE_DIR, IN (the template), OUT (the header), PROJECT_VERSION.
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE rev_status
  OUTPUT_VARIABLE WAGGLE_GIT_COMMIT OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT rev_status EQUAL 0 OR NOT WAGGLE_GIT_COMMIT)
  set(WAGGLE_GIT_COMMIT "unknown")
else()
  execute_process(COMMAND git status --porcelain --untracked-files=no
    WORKING_DIRECTORY ${SOURCE_DIR} OUTPUT_VARIABLE changes ERROR_QUIET)
  if(changes)
    string(APPEND WAGGLE_GIT_COMMIT "-dirty")
  endif()
endif()
configure_file(${IN} ${OUT} @ONLY)
