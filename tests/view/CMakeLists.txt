# The viewer in a real browser: view_test.mjs records a short set 9 run,
# serves it with `waggle view`, and checks the page in headless Chromium.
# Skipped (not passed) without Node, Chromium or tests/view/node_modules.
add_test(NAME View.BrowserShowsTheRecording
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/run.sh $<TARGET_FILE:waggle> ${CMAKE_SOURCE_DIR}
                 ${CMAKE_CURRENT_BINARY_DIR}/out)
set_tests_properties(View.BrowserShowsTheRecording PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)
