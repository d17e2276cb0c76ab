#pragma once
// Writers of a run: every leaf as a mesh file plus report.json (schema 1, the contract the benchmarks and
// later tools read: docs/report.md), into an output folder that appears whole or not at all.
#include <filesystem>
#include <functional>
#include <string>

#include "foliate/pipeline/foliation.hpp"

namespace foliate {

struct RunOutputOptions {
  std::string format = "ply";  ///< leaf file format: ply, obj, off or stl
  std::string input_name;      ///< shown in the report ("default" for the embedded shape)
  std::string input_sha256;    ///< the input file's SHA-256, shown in the report; empty leaves it out
  bool force = false;          ///< replace an existing output folder (only after the new one is complete)
  /// Called with the staging folder after the leaves and the report are written, to add more files
  /// (pictures) that then appear with the run, atomically.
  std::function<void(const std::filesystem::path& staging)> extra_files;
  /// Texture coordinates written with every leaf that has exactly this many faces' worth of corners (the
  /// same-triangulation leaves) when the format is obj; nullptr writes none.
  const TextureCoords* uv = nullptr;
  /// A JSON object whose members are added to report.json (e.g. "same_triangulation"); empty adds nothing.
  std::string extra_report_json;
};

/// The "metrics" object of report.json, as text: the one list of the run's quality figures, which
/// foliate compare writes too.
std::string metrics_json(const FoliationMetrics& metrics);

/// The "input_repair" object of report.json (also in `foliate inspect`'s document), as text.
std::string repair_json(const RepairSummary& repair);

/// The report.json document of a run, as text.
std::string report_json(const Foliation& run, const FoliationOptions& options, const RunOutputOptions& out,
                        double total_seconds);

/// Writes leaf_0000.<format> ... and report.json into `dir`. Everything goes to a staging folder beside
/// `dir` first and is renamed into place at the end, so `dir` is never a mix of two runs. An existing
/// non-empty `dir` is refused with OutputError unless `out.force`.
void write_run(const std::filesystem::path& dir, const Foliation& run, const FoliationOptions& options,
               const RunOutputOptions& out, double total_seconds);

/// Refuses (OutputError) an existing non-empty `dir` unless `force`: called before a long run, so a run
/// is not wasted on a folder it may not write.
void check_output_dir(const std::filesystem::path& dir, bool force);

/// Leaf file name for index k: leaf_0000.ply.
std::string leaf_file_name(int k, const std::string& format);

}  // namespace foliate
