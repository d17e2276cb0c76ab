// foliate render: cross-section pictures of a finished run folder.
#include <iostream>

#include "cli.hpp"
#include "foliate/core/errors.hpp"
#include "foliate/pipeline/run_folder.hpp"
#include "foliate/render/cross_section.hpp"
#include "foliate/render/viewer.hpp"

namespace foliate::cli {
namespace {

struct RenderArgs {
  std::string run_dir, plane = "sheet", out, viewer;
  CrossSectionOptions section;
};

int render(const RenderArgs& a) {
  const RunFolder run = read_run_folder(a.run_dir);
  RenderInput in;
  in.input = run.leaves.front();
  in.injection_point = run.injection_point;
  in.title = run.input + " (" + run.backend + ")";
  const std::size_t n = run.leaves.size();
  for (std::size_t k = 0; k < n; ++k) {
    in.leaves.push_back(run.leaves[k]);
    in.parameters.push_back(n > 1 ? double(k) / double(n - 1) : 0.0);
  }
  const std::string out = a.out.empty() ? (std::filesystem::path(a.run_dir) / "section.png").string() : a.out;
  if (a.plane == "sheet") {
    write_cross_section_sheet_png(out, in, a.section);
  } else {
    write_cross_section_png(out, in, parse_plane(a.plane, run.injection_point), a.section);
  }
  std::cout << out << "\n";
  if (!a.viewer.empty()) {
    write_viewer_html(a.viewer, in);
    std::cout << a.viewer << "\n";
  }
  return kOk;
}

}  // namespace

void add_render(CLI::App& app, int& exit_code) {
  auto a = std::make_shared<RenderArgs>();
  CLI::App* cmd = app.add_subcommand("render", "Draw the leaves of a run folder cut by a plane, as PNG");
  cmd->add_option("run_dir", a->run_dir, "A folder written by foliate run")->required();
  cmd->add_option("--plane", a->plane,
                  "sheet (x, y and z through the injection point), x, y, z, or a,b,c,d for the plane ax+by+cz+d=0")
      ->capture_default_str();
  cmd->add_option("--out", a->out, "PNG file to write (default: RUN_DIR/section.png)");
  cmd->add_option("--width", a->section.width, "Image width in pixels")->capture_default_str();
  cmd->add_option("--line-width", a->section.line_width_px, "Width of the leaf curves in pixels")->capture_default_str();
  cmd->add_option("--viewer", a->viewer, "Also write the interactive viewer to this HTML file");
  cmd->callback([a, &exit_code] { exit_code = render(*a); });
}

}  // namespace foliate::cli
