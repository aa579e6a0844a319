# Every reference to a .md document in a tracked file names a document the
# repository holds (tests/docs/check_refs.py; Python 3, standard library).
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  set(WAGGLE_PYTHON3 ${Python3_EXECUTABLE})
else()
  set(WAGGLE_PYTHON3 python3)
endif()
add_test(NAME Docs.References COMMAND ${WAGGLE_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/check_refs.py ${CMAKE_SOURCE_DIR})
