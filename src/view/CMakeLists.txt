# The viewer's page, embedded: src/view/page/* -> page_data.cc.
set(WAGGLE_PAGE_FILES ${CMAKE_CURRENT_SOURCE_DIR}/page/index.html ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.css
    ${CMAKE_CURRENT_SOURCE_DIR}/page/viewer.js)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/page_data.cc
  COMMAND ${CMAKE_COMMAND} -DPAGE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/page -DOUT=${CMAKE_CURRENT_BINARY_DIR}/page_data.cc
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  DEPENDS ${WAGGLE_PAGE_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed.cmake
  COMMENT "Embedding the viewer's page")
add_library(waggle_view page.cc server.cc ${CMAKE_CURRENT_BINARY_DIR}/page_data.cc)
target_include_directories(waggle_view PUBLIC ${CMAKE_SOURCE_DIR}/src)
target_link_libraries(waggle_view PUBLIC waggle_experiment Boost::boost Threads::Threads)
