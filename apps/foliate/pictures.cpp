#include "pictures.hpp"

#include "foliate/render/cross_section.hpp"
#include "foliate/render/paraview.hpp"
#include "foliate/render/viewer.hpp"

namespace foliate::cli {

RenderInput render_input(const Foliation& run, const std::string& title) {
  RenderInput in;
  in.input = run.input;
  in.injection_point = run.injection_point;
  in.title = title;
  const std::size_t n = run.leaves.size();
  for (std::size_t k = 0; k < n; ++k) {
    in.leaves.push_back(run.leaves[k].mesh);
    in.parameters.push_back(n > 1 ? double(k) / double(n - 1) : 0.0);
  }
  return in;
}

void write_pictures(const std::filesystem::path& dir, const RenderInput& in) {
  write_cross_section_sheet_png(dir / "sections.png", in);
  write_viewer_html(dir / "viewer.html", in);
  write_paraview_series(dir / "paraview", in);
}

}  // namespace foliate::cli
