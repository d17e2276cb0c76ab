#pragma once
// The viewer's web sources, embedded at build time by embed_asset.cmake (generated .cpp files):
// three.js and its OrbitControls from viewer/node_modules (npm, version pinned in viewer/package.json),
// and the viewer's own page and module from viewer/src.
#include <string_view>

namespace foliate::detail {

std::string_view asset_three_module();    // three/build/three.module.min.js
std::string_view asset_orbit_controls();  // three/examples/jsm/controls/OrbitControls.js
std::string_view asset_viewer_module();   // viewer/src/viewer.js
std::string_view asset_viewer_page();     // viewer/src/viewer.html (template)

}  // namespace foliate::detail
