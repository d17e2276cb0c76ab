// The only translation unit that includes CGAL Mesh_3: it compiles slowly.
#include <CGAL/Mesh_complex_3_in_triangulation_3.h>
#include <CGAL/Mesh_criteria_3.h>
#include <CGAL/Mesh_triangulation_3.h>
#include <CGAL/Polyhedral_mesh_domain_3.h>
#include <CGAL/Random.h>
#include <CGAL/make_mesh_3.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <thread>
#include <string>
#include <unordered_map>

#include "foliate/core/errors.hpp"
#include "foliate/core/progress.hpp"
#include "foliate/fem/detail/tet_mesh.hpp"
#include "foliate/mesh/cgal_bridge.hpp"

namespace foliate::detail {
namespace {

using Kernel = CgalKernel;
using Point = Kernel::Point_3;
using Mesh = CgalMesh;
using Domain = CGAL::Polyhedral_mesh_domain_3<Mesh, Kernel>;
using Tr = CGAL::Mesh_triangulation_3<Domain, CGAL::Default, CGAL::Sequential_tag>::type;
using C3t3 = CGAL::Mesh_complex_3_in_triangulation_3<Tr>;
using Criteria = CGAL::Mesh_criteria_3<Tr>;

/// Mesh_3 sizing field: factor * edge_scale * max(|x|, min_radius)^2 (see TetMeshingParams).
struct LocalSize {
  double factor;
  double edge_scale;
  double min_radius;
  double operator()(const Point& p, const int, const Domain::Index&) const {
    const double r = std::max(std::sqrt(p.x() * p.x() + p.y() * p.y() + p.z() * p.z()), min_radius);
    return factor * edge_scale * r * r;
  }
};

Mesh to_cgal(const SurfaceMesh& mesh) {
  Mesh sm;
  try {
    sm = to_cgal_mesh(mesh, "tet meshing: the free surface");
  } catch (const InvalidInput& e) {
    throw SolverError(e.what());  // the flow made it so: a solver failure, not bad input
  }
  if (!CGAL::is_closed(sm)) throw SolverError("tet meshing: the free surface is not closed");
  return sm;
}

/// Mesh_3 cannot call back into foliate, but it polls an atomic flag: while it runs, a watcher thread polls
/// the interrupter every 50 ms and raises the flag, which Mesh_3 checks as it inserts points.
class MeshingWatch {
 public:
  explicit MeshingWatch(Interrupter& interrupter)
      : thread_([this, &interrupter] {
          std::unique_lock<std::mutex> lock(mutex_);
          while (!done_) {
            if (interrupter.wasInterrupted()) stop.store(true, std::memory_order_release);
            wake_.wait_for(lock, std::chrono::milliseconds(50));
          }
        }) {}
  ~MeshingWatch() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    wake_.notify_one();
    thread_.join();
  }
  std::atomic<bool> stop{false};

 private:
  std::mutex mutex_;
  std::condition_variable wake_;
  bool done_ = false;
  std::thread thread_;
};

}  // namespace

TetMesh generate_tet_mesh(const SurfaceMesh& boundary, const TetMeshingParams& params, Interrupter& interrupter) {
  if (!(params.edge_scale > 0)) throw SolverError("tet meshing: the edge scale must be positive");
  const Mesh sm = to_cgal(boundary);
  CGAL::Random rng(params.seed);
  Domain domain(sm, &rng);

  namespace P = CGAL::parameters;
  const LocalSize size{params.facet_size, params.edge_scale, params.min_radius};
  const LocalSize distance{params.facet_distance, params.edge_scale, params.min_radius};
  const LocalSize cell{params.cell_size, params.edge_scale, params.min_radius};
  const Criteria criteria =
      params.cell_size > 0
          ? Criteria(P::facet_angle = params.facet_angle, P::facet_size = size, P::facet_distance = distance,
                     P::cell_radius_edge_ratio = params.cell_radius_edge_ratio, P::cell_size = cell)
          : Criteria(P::facet_angle = params.facet_angle, P::facet_size = size, P::facet_distance = distance,
                     P::cell_radius_edge_ratio = params.cell_radius_edge_ratio);
  // CGAL's default random generator is used by parts of the refinement too: seed it for reproducible meshes.
  CGAL::get_default_random() = CGAL::Random(params.seed);
  CGAL::Mesh_error_code code = CGAL::CGAL_MESH_3_NO_ERROR;
  MeshingWatch watch(interrupter);
  const C3t3 c3t3 = CGAL::make_mesh_3<C3t3>(
      domain, criteria, P::no_perturb(), P::no_exude(),
      P::mesh_3_options(P::pointer_to_stop_atomic_boolean = &watch.stop, P::pointer_to_error_code = &code,
                        P::maximal_number_of_vertices = params.max_vertices));
  if (code == CGAL::CGAL_MESH_3_STOPPED) throw Interrupted("tet meshing was interrupted");
  if (code == CGAL::CGAL_MESH_3_MAXIMAL_NUMBER_OF_VERTICES_REACHED) {
    throw SolverError("tet meshing: Mesh_3 reached the cap of " + std::to_string(params.max_vertices) +
                      " vertices (the free surface has features far finer than its edge length)");
  }

  TetMesh out;
  std::unordered_map<Tr::Vertex_handle, int> index;
  index.reserve(c3t3.triangulation().number_of_vertices());
  out.tets.reserve(c3t3.number_of_cells_in_complex());
  for (auto c = c3t3.cells_in_complex_begin(); c != c3t3.cells_in_complex_end(); ++c) {
    std::array<int, 4> tet;
    for (int k = 0; k < 4; ++k) {
      const auto v = c->vertex(k);
      auto [it, inserted] = index.try_emplace(v, int(out.vertices.size()));
      if (inserted) {
        const auto& p = v->point().point();
        out.vertices.emplace_back(p.x(), p.y(), p.z());
      }
      tet[k] = it->second;
    }
    out.tets.push_back(tet);
  }
  if (out.tets.empty()) throw SolverError("tet meshing: Mesh_3 produced no cells inside the free surface");
  // Triangulation cells are positively oriented; keep the invariant explicit for the FEM code.
  for (auto& t : out.tets) {
    const Vec3& p0 = out.vertices[t[0]];
    if ((out.vertices[t[1]] - p0).dot((out.vertices[t[2]] - p0).cross(out.vertices[t[3]] - p0)) < 0) {
      std::swap(t[2], t[3]);
    }
  }
  return out;
}

}  // namespace foliate::detail
