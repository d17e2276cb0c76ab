foliate_add_test(test_render SOURCES test_cross_section.cpp test_paraview.cpp test_render_input.cpp test_viewer.cpp
                 LIBS foliate::render PNG::PNG nlohmann_json::nlohmann_json)

# Browser test of the viewer: a small program writes viewer.html of a test foliation, then Debian's
# chromium, driven by playwright-core from viewer/node_modules, opens it from disk (viewer/test).
add_executable(render_write_test_viewer write_test_viewer.cpp)
target_link_libraries(render_write_test_viewer PRIVATE foliate::render foliate::mesh foliate_warnings)
set(viewer_html "${CMAKE_CURRENT_BINARY_DIR}/viewer_test/viewer.html")
add_test(NAME render_viewer_write COMMAND render_write_test_viewer "${viewer_html}")
set_tests_properties(render_viewer_write PROPERTIES FIXTURES_SETUP render_viewer_html)
find_program(FOLIATE_NODE node)
if(NOT FOLIATE_NODE)
  # Still registered, so a machine without Node.js fails this test instead of skipping it.
  set(FOLIATE_NODE node)
endif()
add_test(NAME render_viewer_browser
         COMMAND "${FOLIATE_NODE}" "${PROJECT_SOURCE_DIR}/viewer/test/viewer.test.mjs" "${viewer_html}")
set_tests_properties(render_viewer_browser PROPERTIES FIXTURES_REQUIRED render_viewer_html TIMEOUT 180)
