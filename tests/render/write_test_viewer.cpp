// Writes viewer.html of a test foliation for viewer/test/viewer.test.mjs: nested ellipsoids shrinking
// to a small sphere around an off-centre injection point, inside an ellipsoid input.
#include <cstdio>
#include <exception>
#include <filesystem>

#include "foliate/mesh/shapes.hpp"
#include "foliate/render/viewer.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: render_write_test_viewer OUT.html\n");
    return 64;
  }
  try {
    const std::filesystem::path out = argv[1];
    if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
    foliate::RenderInput in;
    const foliate::Vec3 outer(1.0, 0.7, 0.5), inner(0.08, 0.08, 0.08);
    const foliate::Vec3 centre(0, 0, 0), injection(0.3, 0.1, 0.0);
    in.input = foliate::make_ellipsoid(outer, 4, centre);
    in.injection_point = injection;
    in.title = "test foliation: nested ellipsoids";
    const int n = 8;
    for (int i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / (n - 1);
      const foliate::Vec3 radii = (1 - t) * outer + t * inner;
      in.leaves.push_back(foliate::make_ellipsoid(radii, 4, (1 - t) * centre + t * injection));
      in.parameters.push_back(t);
    }
    foliate::write_viewer_html(out, in);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "render_write_test_viewer: %s\n", e.what());
    return 1;
  }
  return 0;
}
