# foliate::render: PNG cross sections (libpng), the self-contained HTML viewer (three.js from npm,
# embedded here at build time) and the ParaView series.
set(viewer_dir "${PROJECT_SOURCE_DIR}/viewer")
set(three_dir "${viewer_dir}/node_modules/three")
set(three_module "${three_dir}/build/three.module.min.js")
set(orbit_controls "${three_dir}/examples/jsm/controls/OrbitControls.js")

# The pinned three version (viewer/package.json) must be the one installed in viewer/node_modules.
file(READ "${viewer_dir}/package.json" viewer_package)
string(JSON three_wanted GET "${viewer_package}" dependencies three)
if(NOT EXISTS "${three_dir}/package.json" OR NOT EXISTS "${three_module}" OR NOT EXISTS "${orbit_controls}")
  message(FATAL_ERROR "foliate: three.js ${three_wanted} is missing from ${viewer_dir}/node_modules; run scripts/setup "
                      "(it runs 'npm ci' in viewer/)")
endif()
file(READ "${three_dir}/package.json" three_package)
string(JSON three_found GET "${three_package}" version)
if(NOT three_found STREQUAL three_wanted)
  message(FATAL_ERROR "foliate: viewer/node_modules holds three ${three_found} but viewer/package.json pins "
                      "${three_wanted}; run scripts/setup (it runs 'npm ci' in viewer/)")
endif()
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${viewer_dir}/package.json" "${three_dir}/package.json")

set(embedded_sources)
foreach(asset IN ITEMS "asset_three_module|${three_module}" "asset_orbit_controls|${orbit_controls}"
                       "asset_viewer_module|${viewer_dir}/src/viewer.js" "asset_viewer_page|${viewer_dir}/src/viewer.html")
  string(REPLACE "|" ";" parts "${asset}")
  list(GET parts 0 name)
  list(GET parts 1 input)
  set(output "${CMAKE_CURRENT_BINARY_DIR}/${name}.cpp")
  add_custom_command(OUTPUT "${output}"
                     COMMAND "${CMAKE_COMMAND}" -DINPUT=${input} -DOUTPUT=${output} -DNAME=${name}
                             -P "${CMAKE_CURRENT_SOURCE_DIR}/embed_asset.cmake"
                     DEPENDS "${input}" "${CMAKE_CURRENT_SOURCE_DIR}/embed_asset.cmake"
                     COMMENT "Embedding ${input}" VERBATIM)
  list(APPEND embedded_sources "${output}")
endforeach()

add_library(foliate_render render_input.cpp cross_section.cpp viewer.cpp paraview.cpp detail/canvas.cpp
                           detail/bitmap_font.cpp detail/base64.cpp ${embedded_sources})
add_library(foliate::render ALIAS foliate_render)
target_link_libraries(foliate_render PUBLIC foliate::mesh foliate::core PRIVATE PNG::PNG $<BUILD_INTERFACE:foliate_warnings>)
target_compile_definitions(foliate_render PRIVATE FOLIATE_THREE_VERSION="${three_found}")
