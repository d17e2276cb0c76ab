#pragma once
// The pictures written with every run: a three-plane cross-section sheet, the HTML viewer, the ParaView
// series (docs/render.md).
#include <filesystem>

#include "foliate/pipeline/foliation.hpp"
#include "foliate/render/render_input.hpp"

namespace foliate::cli {

/// Leaves, parameters (leaf index / (n - 1)) and injection point of a finished foliation.
RenderInput render_input(const Foliation& run, const std::string& title);

/// Writes sections.png, viewer.html and paraview/leaves.pvd (+ .vtp) into `dir`.
void write_pictures(const std::filesystem::path& dir, const RenderInput& in);

}  // namespace foliate::cli
