// Foliates a sphere from an off-centre point with the FEM backend for a few steps through the installed
// package, checks that the leaves nest and shrink, and writes the HTML viewer (its three.js is embedded in
// foliate::render, so nothing here needs the viewer's node_modules).
#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>

#include "foliate/core/progress.hpp"
#include "foliate/mesh/shapes.hpp"
#include "foliate/metrics/nesting.hpp"
#include "foliate/pipeline/foliation.hpp"
#include "foliate/render/render_input.hpp"
#include "foliate/render/viewer.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: consumer VIEWER.html\n");
    return 2;
  }
  foliate::FoliationOptions options;
  options.backend = "fem";
  options.leaves = 4;
  options.flow.max_steps = 4;
  options.injection_point = foliate::Vec3(0.3, 0.1, 0.0);
  foliate::Interrupter never;
  const foliate::Foliation f = foliate::foliate_mesh(foliate::make_sphere(1.0, 3), options, never);
  if (f.leaves.size() < 3) {
    std::fprintf(stderr, "consumer: %zu leaves, expected at least 3\n", f.leaves.size());
    return 1;
  }
  for (std::size_t k = 0; k + 1 < f.leaves.size(); ++k) {
    const foliate::Leaf& outer = f.leaves[k];
    const foliate::Leaf& inner = f.leaves[k + 1];
    if (!foliate::check_nesting(outer.mesh, inner.mesh, foliate::kEveryVertex).nested() ||
        !(inner.volume < outer.volume)) {
      std::fprintf(stderr, "consumer: leaf %zu is not inside leaf %zu\n", k + 1, k);
      return 1;
    }
  }
  foliate::RenderInput pictures;
  pictures.input = f.input;
  for (std::size_t k = 0; k < f.leaves.size(); ++k) {
    pictures.leaves.push_back(f.leaves[k].mesh);
    pictures.parameters.push_back(double(k) / double(f.leaves.size() - 1));
  }
  pictures.injection_point = f.injection_point;
  foliate::write_viewer_html(argv[1], pictures);
  std::ifstream html(argv[1]);
  const std::string text((std::istreambuf_iterator<char>(html)), std::istreambuf_iterator<char>());
  if (text.find("OrbitControls") == std::string::npos) {
    std::fprintf(stderr, "consumer: the viewer lacks the embedded three.js controls\n");
    return 1;
  }
  std::printf("consumer: %zu nested leaves\n", f.leaves.size());
  return 0;
}
