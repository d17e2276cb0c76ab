#pragma once
// A self-contained interactive 3D viewer of a foliation: one HTML file that opens offline from disk.
// three.js (the npm package pinned in viewer/package.json, embedded at build time) draws the leaves
// coloured by parameter; a slider walks over the leaves, a clipping plane (axis, position, side) cuts
// them open, and toggles show the inner leaves and the input.
#include <filesystem>

#include "foliate/render/render_input.hpp"

namespace foliate {

/// Writes the viewer (atomically). Meshes are embedded as base64 little-endian Float32 positions
/// (relative to the input's bounding-box centre) and Uint32 triangle indices. Throws UsageError on invalid
/// input, OutputError/IoError when the file cannot be written.
void write_viewer_html(const std::filesystem::path& html, const RenderInput& in);

}  // namespace foliate
