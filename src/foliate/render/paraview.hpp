#pragma once
// ParaView output: the leaves as a time series. dir/leaves.pvd names one PolyData file per leaf
// (dir/leaf_0000.vtp, ...) with the leaf index as its timestep, so ParaView's time slider walks from the
// outermost leaf to the innermost; dir/input.vtp holds the input boundary.
#include <filesystem>

#include "foliate/render/render_input.hpp"

namespace foliate {

/// Creates `dir` if needed and writes leaves.pvd, leaf_NNNN.vtp (binary VTK XML PolyData, Float64 points,
/// a point array "parameter" holding the leaf parameter, a field "leaf_index") and input.vtp. Every file is
/// written atomically, the .pvd last. Throws UsageError on invalid input, OutputError/IoError on failure.
void write_paraview_series(const std::filesystem::path& dir, const RenderInput& in);

}  // namespace foliate
