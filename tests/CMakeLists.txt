# waggle_add_test(NAME source... LIBS lib...): one GoogleTest binary, its tests
# discovered by ctest.
function(waggle_add_test name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${ARG_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main waggle_options)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE WAGGLE_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

foreach(dir core net world robots experiment analysis cli layers view docs)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()

# The fuzz targets' corpora, replayed in every test build (tests/fuzz/replay.cmake);
# the libFuzzer build itself is WAGGLE_FUZZ (bash waggle.sh fuzz).
if(NOT WAGGLE_FUZZ)
  include(${CMAKE_CURRENT_SOURCE_DIR}/fuzz/replay.cmake)
endif()
