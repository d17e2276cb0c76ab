#include "foliate/fem/fem_backend.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "foliate/core/errors.hpp"
#include "foliate/fem/detail/surface_ops.hpp"
#include "foliate/fem/detail/tet_mesh.hpp"
#include "foliate/fem/detail/tet_potential.hpp"
#include "foliate/fem/detail/tet_repair.hpp"
#include "foliate/inversion/inversion.hpp"
#include "foliate/mesh/detail/self_intersections.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/remesh/remesh.hpp"

namespace foliate {
namespace {

using detail::SurfacePoint;

/// G(x) = -1 / (4 pi |x|), the free-space Green's function with Laplace G = delta_0 (Section 2.2).
double green(const Vec3& x) { return -1.0 / (4.0 * M_PI * x.norm()); }

/// grad G(x) = x / (4 pi |x|^3), evaluated analytically (the split Phi = Q G + g of Eq. 5).
Vec3 grad_green(const Vec3& x) {
  const double r = x.norm();
  return x / (4.0 * M_PI * r * r * r);
}

/// Area-weighted unit vertex normals for the positions `p` on the faces `faces`.
std::vector<Vec3> normals(const std::vector<Face>& faces, const std::vector<Vec3>& p) {
  std::vector<Vec3> n(p.size(), Vec3::Zero());
  for (const Face& f : faces) {
    const Vec3 a = (p[f[1]] - p[f[0]]).cross(p[f[2]] - p[f[0]]);
    for (int k = 0; k < 3; ++k) n[f[k]] += a;
  }
  for (Vec3& v : n) {
    const double len = v.norm();
    if (len > 0) v /= len;
  }
  return n;
}

/// Normalized-space edge length of a surface in inverted coordinates (the inversion is its own inverse).
double normalized_edge_length(const SurfaceMesh& inverted) { return mean_edge_length(invert_mesh(inverted)); }

/// Mean normalized edge length above which an input is too coarse to size the tets by (CGAL's cube.off 1.25,
/// beam.off 0.52, sphere.off 0.29; eight.off 0.13 and hand.off 0.068 run as given).
constexpr double kCoarseEdge = 0.15;
/// The mean normalized edge a coarse input is remeshed to, when --fem-surface-faces is 0: about 2300 faces on
/// a cube (cube.off converges from 600, beam.off from 2000; docs/fem.md).
constexpr double kCoarseTargetEdge = 0.06;
/// ... and at least this many faces, for thin shapes (beam.off converges from 2000, not at 1000).
constexpr int kCoarseMinFaces = 2000;
/// Dihedral angle above which a coarse input's edges are kept by its first remeshing (a cube's: 90 degrees).
constexpr double kInputFeatureAngle = 60.0;

void check_options(const FemOptions& o) {
  check_option_table("fem", o);
  if (o.surgery.t2 <= o.surgery.t1) throw UsageError("fem: the surgery thresholds need t1 < t2");
}

class FemBackend final : public FlowBackend {
 public:
  explicit FemBackend(const FemOptions& options)
      : options_((check_options(options), options)),
        potential_(options.use_cholmod ? detail::LinearSolver::kCholmodSupernodal
                                       : detail::LinearSolver::kEigenLdlt),
        rule_(options.surgery.t1, options.surgery.t2) {}

  std::string name() const override { return "fem"; }

  void initialize(const SurfaceMesh& inverted_boundary, Interrupter& interrupter) override {
    if (inverted_boundary.empty()) throw InvalidInput("fem: the inverted boundary has no faces");
    for (const Vec3& p : inverted_boundary.vertices) {
      if (!p.allFinite() || !(p.norm() > 0)) {
        throw InvalidInput("fem: the inverted boundary has a non-finite vertex or one at the source");
      }
    }
    stats_ = Stats{};
    interrupter_ = &interrupter;
    surface_ = inverted_boundary;
    // The input's resolution, not the refinement's: remeshing and the tet sizing keep the input's face count.
    target_faces_ = options_.surface_faces > 0 ? options_.surface_faces : int(inverted_boundary.faces.size());
    edge_scale_ = normalized_edge_length(inverted_boundary);
    if (edge_scale_ > kCoarseEdge) {
      // The tets are sized by the surface's edges: a polyhedron of a few dozen faces gives a tet mesh
      // without an interior vertex. It is remeshed in normalized coordinates with its sharp edges kept
      // (vertices slide along them), so the flow starts from the input's shape at a resolution that can
      // carry it; leaf 0 is still the input itself.
      if (options_.surface_faces == 0) {
        const double area = surface_area(invert_mesh(inverted_boundary));
        const double edge = kCoarseTargetEdge;
        const int faces = int(std::ceil(4.0 * area / (std::sqrt(3.0) * edge * edge)));
        target_faces_ = std::max({target_faces_, kCoarseMinFaces, faces});
      }
      check_interrupt(interrupter, "fem initialize");
      remesh_surface("fem initialize", kInputFeatureAngle);
      stats_.add_count("initial_remeshed_faces", double(surface_.faces.size()));
    }
    if (options_.refine_input > 0) {
      // Flat triangles near the source invert, vertex by vertex, to flat triangles that depart from the exact
      // image of the input by many times their own size (inversion.hpp): dino.off from a point inside its
      // body folds at step 1 from the plain inverted input and converges from the refined one (docs/fem.md).
      surface_ = refine_inverted(surface_, options_.refine_input * mean_edge_length(surface_));
      stats_.add_count("initial_refined_faces", double(surface_.faces.size()));
    }
    step_ = 0;
    surgeries_.clear();
    warnings_.clear();
    rule_.reset();
    refused_over_t2_ = 0;
    check_interrupt(interrupter, "fem initialize");
    regenerate("fem initialize");
    stats_.counts["regenerations"] = 0;  // the first mesh is not a regeneration
    record_sizes();
  }

  void advance(double q, double dtau, Interrupter& interrupter) override {
    if (potential_.mesh().tets.empty()) throw UsageError("fem: advance() before initialize()");
    if (!(q < 0) || !std::isfinite(q)) throw UsageError("fem: the injection rate must be negative (injection)");
    if (!(dtau > 0) || !std::isfinite(dtau)) throw UsageError("fem: dtau must be positive");
    ++step_;
    interrupter_ = &interrupter;
    const std::string stage = "fem step " + std::to_string(step_);

    if (tet_age_ >= options_.regenerate_every) {
      check_interrupt(interrupter, stage.c_str());
      stats_.add_count("regenerations", 1);
      regenerate(stage + " (tet meshing)");
    }
    // The update is explicit: a surface mode of wavelength lambda relaxes at a rate ~ u_n / lambda, so a
    // vertex that moves several of its edge lengths in one update overshoots (the bumps it creates grow from
    // step to step, and u_n turns negative near fast tips). The step is therefore split into sub-steps in which
    // no vertex moves more than max_move of its mean edge length; the driver's dtau and Q are unchanged.
    double remaining = dtau;
    int substeps = 0;
    while (remaining > 0) {
      check_interrupt(interrupter, stage.c_str());
      std::vector<SurfacePoint> samples;
      const std::vector<Vec3> grad_g0 = surface_grad_g(q, samples, stage);
      double h = remaining;
      const double h_stable = stable_step(grad_g0, q), h_cap = dtau / options_.max_substeps;
      // What limits the sub-steps: the fastest vertex's max_move (Section 2.7's explicit update), unless the
      // max_substeps cap overrides it and that vertex moves farther.
      stats_.add_count("substeps_at_cap", h_stable < h_cap ? 1 : 0);
      const double h_max = std::max(h_stable, h_cap);
      if (h_max < remaining) {
        // Equal sub-steps over what is left, so that the last one is not a sliver of time.
        h = remaining / std::ceil(remaining / h_max);
      }
      ++substeps;
      if (!substep(q, h, grad_g0, samples, stage)) continue;  // cut at a contact: the time is still to go
      remaining = remaining - h > 1e-12 * dtau ? remaining - h : 0.0;
    }
    stats_.add_count("substeps", substeps);
    stats_.counts["max_substeps"] = std::max(stats_.counts["max_substeps"], double(substeps));
    ++tet_age_;
    if (options_.remesh_every > 0 && step_ % options_.remesh_every == 0) {
      check_interrupt(interrupter, stage.c_str());
      remesh_surface(stage);
    }
    if (options_.surgery.criterion != SurgeryCriterion::Off) {
      check_interrupt(interrupter, stage.c_str());
      surgery(stage);
    }
    stats_.add_count("steps", 1);
    record_sizes();
  }

  void save() override {
    saved_ = Saved{surface_, step_, rule_, refused_over_t2_, surgeries_.size(), warnings_.size()};
  }

  void restore() override {
    surface_ = saved_.surface;
    step_ = saved_.step;
    rule_ = saved_.rule;
    refused_over_t2_ = saved_.refused_over_t2;
    surgeries_.resize(saved_.surgeries);
    warnings_.resize(saved_.warnings);
    // The tets followed the surface through the taken-back step: they are rebuilt on the restored one.
    stats_.add_count("regenerations", 1);
    regenerate("fem step " + std::to_string(step_ + 1) + " (tet meshing after a rejected try)");
    record_sizes();
  }

  // The tets as they moved (Section 2.8), not regenerated, and Eq. 16's mu of their generation: a resumed
  // flow then takes the same solves and so the same steps.
  void write_state(StateWriter& w) const override {
    w.put_all(surface_, potential_.mesh().vertices, potential_.mesh().tets, stats_, mu_, edge_scale_, target_faces_,
              step_, tet_age_, rule_.previous(), refused_over_t2_, std::uint64_t(surgeries_.size()));
    for (const SurgeryEvent& e : surgeries_) put_event(w, e);
    w.put(warnings_);
  }

  void read_state(StateReader& r, Interrupter& interrupter) override {
    interrupter_ = &interrupter;
    detail::TetMesh tets;
    int previous = -1;
    r.get_all(surface_, tets.vertices, tets.tets, stats_, mu_, edge_scale_, target_faces_, step_, tet_age_, previous,
              refused_over_t2_);
    for (const auto& t : tets.tets)
      for (int v : t)
        if (v < 0 || std::size_t(v) >= tets.vertices.size()) r.fail("a tet names a vertex that does not exist");
    rule_.set_previous(previous);
    surgeries_.clear();
    for (auto n = r.get<std::uint64_t>(); n > 0; --n) surgeries_.push_back(get_event(r));
    r.get(warnings_);
    if (surface_.empty() || tets.tets.empty()) r.fail("it holds no free surface or no tets");
    // The same factorization the moved tets had: the analysis depends on the connectivity alone.
    potential_.set_mesh(std::move(tets), "fem resume");
    record_sizes();
  }

  SurfaceMesh free_surface() const override { return surface_; }
  const Stats& stats() const override { return stats_; }

  std::vector<SurgeryEvent> surgeries() const override { return surgeries_; }
  std::vector<std::string> warnings() const override { return warnings_; }

  std::map<std::string, double> option_values() const override { return option_table_values(options_); }

 private:
  /// One explicit update over h: predictor with grad_g0 (computed on the current surface; `samples` holds
  /// the projections of the tet boundary onto it), optional Heun corrector, Eq. 16 regularization; then the
  /// tets follow the new surface (Section 2.8), or are regenerated on it when that would invert one. Returns
  /// false when, instead, a handle was cut where the update would have made the surface pass through itself.
  bool substep(double q, double h, const std::vector<Vec3>& grad_g0, std::vector<SurfacePoint>& samples,
               const std::string& stage) {
    const std::vector<Vec3> x0 = surface_.vertices;
    std::vector<Vec3> x1 = integrate(x0, grad_g0, grad_g0, q, h);
    if (options_.corrector) {
      // Corrector: the tets follow the predicted surface, grad g is solved there again, and the update is redone
      // with grad g interpolated linearly in time between both (trapezoidal rule on g: second order).
      surface_.vertices = x1;
      follow_surface(samples, x1, stage + " (corrector)");
      const std::vector<Vec3> grad_g1 = surface_grad_g(q, samples, stage + " (corrector)");
      surface_.vertices = x0;
      x1 = integrate(x0, grad_g0, grad_g1, q, h);
    }
    if (mu_ > 0) {
      // Eq. 16 with the Laplacian of the surface at the start of the update (surface_ holds x0 here).
      ScopedTimer t(stats_, "evolution");
      x1 = detail::regularized_positions(detail::cotan_laplacian(surface_), x1, options_.eps2 * mu_,
                                         stage + " (evolution)");
    }
    // The exact flow only grows the domain (u_n > 0): a volume that does not grow means the surface folded.
    const double volume_before = enclosed_volume(surface_);
    surface_.vertices = x1;
    if (options_.thin_relax > 0) {
      // Parts thinner than the surface's edges (a finger's thread after its sides met, a fold) are not resolved
      // by the tets and only drift; relaxing them lets them retract as the exact flow retracts them
      // (docs/fem.md, "Thin parts").
      ScopedTimer t(stats_, "evolution");
      stats_.add_count("thin_vertices",
                       detail::relax_thin_parts(surface_, options_.thin_relax, options_.thin_relax_iterations));
      x1 = surface_.vertices;
    }
    if (contact_surgery(x0, stage)) return false;
    // The inversion is centred on the source, so 1 / |x| is a vertex's distance from it in normalized
    // coordinates. The exact front moves a fraction of that per step (Section 3.1); a vertex that more than
    // halves it in one update ran ahead of the surface's resolution towards the source (repaired
    // open_cube.off: a vertex 6e-9 from it, whose inverted domain Mesh_3 meshed without an interior vertex).
    for (std::size_t i = 0; i < x0.size(); ++i) {
      if (surface_.vertices[i].norm() > 2.0 * x0[i].norm()) {
        throw StepRejected(stage + ": a free-surface vertex moved more than half way to the source");
      }
    }
    if (!(enclosed_volume(surface_) > volume_before)) {
      throw StepRejected(stage + ": the free surface folded (its enclosed volume did not grow)");
    }
    follow_surface(samples, x1, stage);
    return true;
  }

  /// The contact criterion (SurgeryOptions::contact): surface_ holds the update's result, `x0` the positions
  /// before it. When the leaf would intersect itself at genus above 0 and removing the faces involved, with the
  /// criterion's degenerate faces and grown ring by ring, from the surface at x0 lowers its genus and gives a
  /// surface free of self-intersections (filled and remeshed), that surgery is made there and true returned;
  /// otherwise surface_ is left as the update gave it.
  bool contact_surgery(const std::vector<Vec3>& x0, const std::string& stage) {
    if (!options_.surgery.contact || options_.surgery.criterion == SurgeryCriterion::Off) return false;
    if (genus(surface_) == 0) return false;
    std::optional<ScopedTimer> t(std::in_place, stats_, "surgery");
    std::vector<int> contact;
    try {
      contact = detail::self_intersecting_faces(invert_mesh(surface_), 100000, interrupter_);
    } catch (const InvalidInput&) {
      return false;  // not a manifold: the fold test and the tet move answer for it
    }
    if (contact.empty()) return false;
    stats_.add_count("contact_updates", 1);
    SurfaceMesh before = surface_;
    before.vertices = x0;
    std::vector<char> chosen(before.faces.size(), 0);
    for (int f : contact) chosen[f] = 1;
    // With the degenerate faces of the step's criterion: the thin part around the contact goes with the cut,
    // not only the band where the sides meet (its stubs would cross next).
    for (int f : degenerate_faces(before).faces) chosen[f] = 1;
    // Ring k >= 1: every face touching the chosen faces' vertices grown by k - 1 vertex rings.
    const std::vector<std::vector<int>> neighbours = vertex_neighbours(before);
    std::vector<char> region(before.vertices.size(), 0);
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      if (chosen[i]) for (int v : before.faces[i]) region[v] = 1;
    }
    for (int ring = 0; ring <= kContactRings; ++ring) {
      if (ring > 1) grow_by_one_ring(region, neighbours);
      std::vector<int> faces;
      for (std::size_t i = 0; i < before.faces.size(); ++i) {
        const Face& f = before.faces[i];
        if (ring == 0 ? chosen[i] : region[f[0]] || region[f[1]] || region[f[2]]) faces.push_back(int(i));
      }
      SurgeryResult r;
      try {
        r = remove_and_fill(before, faces);
      } catch (const SolverError& e) {
        throw SolverError(stage + " (contact surgery): " + e.what());
      }
      // A removal that cuts off more of the surface than it removes at the contact cuts the handle twice (two
      // sites in one sub-step): knot1.off lost a third of its leaf that way, and the next step folded. One
      // site at a time, as the flow pinches them.
      if (!r.applied || 2 * r.faces_cut_off > r.faces_removed) continue;
      // A filled opening that passes through the rest of the surface, as filled or as remeshed, would trade
      // one crossing for another.
      SurfaceMesh updated = std::move(surface_);
      const double edge_scale = edge_scale_;
      surface_ = std::move(r.surface);
      remesh_surface(stage + " (after surgery)");
      if (detail::find_self_intersections(invert_mesh(surface_), interrupter_).pairs > 0) {
        surface_ = std::move(updated);
        edge_scale_ = edge_scale;
        continue;
      }
      t.reset();
      record_surgery(int(contact.size()), "contact", r, stage);
      return true;
    }
    stats_.add_count("contacts_unresolved", 1);
    return false;
  }

  /// Moves the tets onto the surface with vertices `moved` (same connectivity as the one `samples` were
  /// projected on), repairs them where the move inverts tets, and regenerates them there when that fails
  /// (counted).
  void follow_surface(const std::vector<SurfacePoint>& samples, const std::vector<Vec3>& moved,
                      const std::string& stage) {
    if (move_tets(samples, moved, stage + " (tet move)")) return;
    stats_.add_count("early_regenerations", 1);
    stats_.add_count("regenerations", 1);
    regenerate(stage + " (tet meshing)");
  }

  /// The largest sub-step over which no vertex of the current surface moves more than max_move of its mean
  /// incident edge length. Also counts the vertices with u_n <= 0, where the exact flow has u_n > 0
  /// everywhere (Section 2.2).
  double stable_step(const std::vector<Vec3>& grad_g, double q) {
    const std::vector<Vec3>& x = surface_.vertices;
    std::vector<double> length(x.size(), 0.0), count(x.size(), 0.0);
    for (const Face& f : surface_.faces) {
      for (int k = 0; k < 3; ++k) {
        const int a = f[k], b = f[(k + 1) % 3];
        const double l = (x[a] - x[b]).norm();
        length[a] += l;
        length[b] += l;
        count[a] += 1;
        count[b] += 1;
      }
    }
    const std::vector<Vec3> nrm = normals(surface_.faces, x);
    double h = std::numeric_limits<double>::infinity();
    int outward_violations = 0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      const double u_n = -(q * grad_green(x[i]) + grad_g[i]).dot(nrm[i]);
      if (!(u_n > 0)) ++outward_violations;
      const double speed = std::abs(u_n);
      if (count[i] > 0 && speed > 0) h = std::min(h, options_.max_move * length[i] / (count[i] * speed));
    }
    stats_.add_count("outward_violations", outward_violations);
    return h;
  }

  void regenerate(const std::string& stage) {
    detail::TetMesh tets;
    {
      ScopedTimer t(stats_, "tet_meshing");
      tets = detail::generate_tet_mesh(surface_, detail::tet_meshing_params(options_, surface_, edge_scale_),
                                       *interrupter_);
    }
    {
      ScopedTimer t(stats_, "fem_solve");
      potential_.set_mesh(std::move(tets), stage);
      stats_.add_count("factorizations", 1);
    }
    {
      // mu of Eq. 16 is costly (an eigen-solve): computed once per tet mesh, and only when the term is not
      // negligible; mu_ = 0 marks it as skipped.
      ScopedTimer t(stats_, "evolution");
      const detail::SpMat l = detail::cotan_laplacian(surface_);
      if (!(detail::eq16_move_bound(l, surface_.vertices, options_.eps2) < detail::kEq16Negligible)) {
        mu_ = detail::smallest_nonzero_eigenvalue(l, stage + " (surface spectrum)");
      } else {
        mu_ = 0.0;
        stats_.add_count("eq16_skipped", 1);
      }
    }
    tet_age_ = 0;
  }

  /// grad g at the surface vertices: Dirichlet solve with g = -Q G on the tet boundary (Eqs. 11 to 13),
  /// volume-weighted vertex gradients (Section 2.5), projection and least-squares transfer (Eq. 15).
  /// `samples` receives the projections of the tet boundary vertices onto the surface.
  std::vector<Vec3> surface_grad_g(double q, std::vector<SurfacePoint>& samples, const std::string& stage) {
    const std::vector<int>& boundary = potential_.boundary();
    const std::vector<Vec3>& tv = potential_.mesh().vertices;
    std::vector<Vec3> grads;
    {
      ScopedTimer t(stats_, "fem_solve");
      Eigen::MatrixXd g_b(boundary.size(), 1);
      for (std::size_t k = 0; k < boundary.size(); ++k) g_b(k, 0) = -q * green(tv[boundary[k]]);
      const Eigen::MatrixXd g = potential_.solve_dirichlet(g_b, stage + " (potential solve)");
      stats_.add_count("linear_solves", 1);
      grads = potential_.boundary_gradients(g.col(0));
    }
    ScopedTimer t(stats_, "transfer");
    std::vector<Vec3> points(boundary.size());
    for (std::size_t k = 0; k < boundary.size(); ++k) points[k] = tv[boundary[k]];
    samples = detail::project_onto(surface_, points);
    Eigen::MatrixXd values(grads.size(), 3);
    for (std::size_t k = 0; k < grads.size(); ++k) values.row(k) = grads[k].transpose();
    const Eigen::MatrixXd x = detail::transfer_to_vertices(surface_, detail::cotan_laplacian(surface_), samples, values, options_.eps1,
                                                           options_.transfer_lumped, stage + " (transfer)");
    std::vector<Vec3> out(x.rows());
    for (Eigen::Index i = 0; i < x.rows(); ++i) out[i] = x.row(i).transpose();
    return out;
  }

  /// Moves the vertices along their normals by the normal velocity u_n = -(grad Phi . n) (Eq. 8) over dtau,
  /// RK4 in `evolution_substeps` sub-steps. Q grad G is exact at every stage; grad g per vertex is
  /// interpolated linearly in time from grad_g0 (start) to grad_g1 (end).
  std::vector<Vec3> integrate(const std::vector<Vec3>& x0, const std::vector<Vec3>& grad_g0,
                              const std::vector<Vec3>& grad_g1, double q, double dtau) {
    ScopedTimer t(stats_, "evolution");
    const int n = int(x0.size());
    auto velocity = [&](const std::vector<Vec3>& x, double s) {
      const std::vector<Vec3> nrm = normals(surface_.faces, x);
      std::vector<Vec3> v(n);
      for (int i = 0; i < n; ++i) {
        const Vec3 grad_phi = q * grad_green(x[i]) + (1.0 - s) * grad_g0[i] + s * grad_g1[i];
        v[i] = -grad_phi.dot(nrm[i]) * nrm[i];
      }
      return v;
    };
    auto axpy = [n](const std::vector<Vec3>& x, double a, const std::vector<Vec3>& k) {
      std::vector<Vec3> y(n);
      for (int i = 0; i < n; ++i) y[i] = x[i] + a * k[i];
      return y;
    };
    const int m = options_.evolution_substeps;
    const double h = dtau / m;
    std::vector<Vec3> x = x0;
    for (int s = 0; s < m; ++s) {
      const double s0 = double(s) / m, ds = 1.0 / m;
      const auto k1 = velocity(x, s0);
      const auto k2 = velocity(axpy(x, 0.5 * h, k1), s0 + 0.5 * ds);
      const auto k3 = velocity(axpy(x, 0.5 * h, k2), s0 + 0.5 * ds);
      const auto k4 = velocity(axpy(x, h, k3), s0 + ds);
      for (int i = 0; i < n; ++i) x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    return x;
  }

  /// Section 2.8: the tet boundary vertices move to their projections' images on the moved surface, the
  /// interior vertices by the harmonic extension L_II w_I = -L_IB w_B (reusing the factorization). Returns false
  /// (and leaves the tets as they were) when the move would invert a tet that the repair cannot mend.
  bool move_tets(const std::vector<SurfacePoint>& samples, const std::vector<Vec3>& moved_surface,
                 const std::string& stage) {
    ScopedTimer t(stats_, "fem_solve");
    const std::vector<int>& boundary = potential_.boundary();
    const std::vector<Vec3>& tv = potential_.mesh().vertices;
    Eigen::MatrixXd w_b(boundary.size(), 3);
    for (std::size_t k = 0; k < boundary.size(); ++k) {
      w_b.row(k) = (detail::evaluate(surface_, moved_surface, samples[k]) - tv[boundary[k]]).transpose();
    }
    const Eigen::MatrixXd w = potential_.solve_dirichlet(w_b, stage);
    stats_.add_count("linear_solves", 1);
    std::vector<Vec3> moved(tv.size());
    for (std::size_t i = 0; i < tv.size(); ++i) moved[i] = tv[i] + w.row(i).transpose();
    if (!(potential_.min_volume(moved) > 0)) return options_.tet_repair && repair_tets(std::move(moved), stage);
    potential_.set_positions(std::move(moved), stage);
    stats_.add_count("factorizations", 1);
    return true;
  }

  /// The tets a move inverts have a vertex on the boundary, most of them all four (hand.off's run and bear.off's
  /// first steps: all 508, 331 all four; docs/fem.md): the boundary's own motion flips tets lying on
  /// it, which no interior move undoes. The local repair removes those folded over the boundary (two or more
  /// boundary faces) and relocates interior vertices of the others, for a fraction of a Mesh_3 regeneration
  /// (detail/tet_repair.hpp).
  bool repair_tets(std::vector<Vec3> moved, const std::string& stage) {
    detail::TetMesh mesh{std::move(moved), potential_.mesh().tets};
    std::vector<char> fixed(mesh.vertices.size(), 0);
    for (int b : potential_.boundary()) fixed[b] = 1;
    const detail::TetRepairResult r = detail::repair_inverted_tets(mesh, fixed);
    stats_.add_count("tet_moves_inverting", 1);
    stats_.add_count("inverted_tets", r.inverted);
    stats_.add_count("inverted_boundary_tets", r.inverted_boundary);
    if (!r.repaired) return false;
    stats_.add_count("tet_repairs", 1);
    stats_.add_count("tets_removed", r.peeled);
    stats_.add_count("tet_vertices_relocated", r.relocated);
    if (r.connectivity_changed) {
      potential_.set_mesh(std::move(mesh), stage + " (repaired tets)");
    } else {
      potential_.set_positions(std::move(mesh.vertices), stage + " (repaired tets)");
    }
    stats_.add_count("factorizations", 1);
    return true;
  }

  /// Isotropic remeshing in normalized coordinates (the surface inverted back), where a uniform edge length is
  /// a uniform resolution of the leaf; the target keeps the face count at target_faces_.
  void remesh_surface(const std::string& stage, double feature_angle_deg = 0.0) {
    ScopedTimer t(stats_, "remeshing");
    const SurfaceMesh normalized = invert_mesh(surface_);
    RemeshOptions ro;
    ro.target_edge_length = std::sqrt(4.0 * surface_area(normalized) / (std::sqrt(3.0) * target_faces_));
    ro.iterations = options_.remesh_iterations;
    ro.feature_angle_deg = feature_angle_deg;
    // On the smooth surface, not inscribed in the last one's flat faces: inscribed, every remeshing moved the
    // leaf inwards by the chords' sagitta, knot1.off's volume law 9.6 % (docs/fem.md, Measurements). Not at
    // the first step's: the surface still has the input's flat faces, which are the domain (leaf 0), not a
    // sampling.
    ro.smooth = feature_angle_deg == 0 && step_ > options_.remesh_every;
    ro.interrupter = interrupter_;
    try {
      const SurfaceMesh remeshed = isotropic_remesh(normalized, ro);
      surface_ = invert_mesh(remeshed);
      edge_scale_ = mean_edge_length(remeshed);
    } catch (const InvalidInput& e) {
      throw SolverError(stage + " (remeshing): " + e.what());
    }
    stats_.add_count("remeshings", 1);
  }

  /// Section 2.9, once per evolution iteration (driver step): count the degenerate faces d, let the t1/t2 rule
  /// decide, and remove them only when the genus drops; then fill the openings, remesh and regenerate the tets.
  /// Only while the genus is above 0: a genus-0 surface has no handle to cut, so genus-0 runs are unchanged
  /// (and pay nothing). A count above t2, "the maximal number of degenerate triangles allowed to exist
  /// unhandled", whose removal would not lower the genus is a singularity the heuristic cannot resolve (the
  /// paper's spring, Fig. 9): SolverError, the leaves so far are kept.
  void surgery(const std::string& stage) {
    const int g = genus(surface_);
    if (g == 0) return;
    std::optional<ScopedTimer> t(std::in_place, stats_, "surgery");  // detection and removal, not the remeshing
    const DegenerateFaces found = degenerate_faces(surface_);
    const int d = int(found.faces.size());
    stats_.counts["degenerate_faces_max"] = std::max(stats_.counts["degenerate_faces_max"], double(d));
    if (d <= options_.surgery.t2) refused_over_t2_ = 0;
    if (!rule_.remove(d)) return;
    SurgeryResult r;
    try {
      r = remove_and_fill(surface_, found.faces);
    } catch (const SolverError& e) {
      throw SolverError(stage + " (surgery): " + e.what());
    }
    if (!r.applied) {
      stats_.add_count("surgeries_refused", 1);
      // Over t2 on `patience` iterations in a row, each refused: the degenerate region is not a handle the flow
      // is about to cut, and it does not go away (the paper's spring, Fig. 9).
      if (d > options_.surgery.t2) ++refused_over_t2_;
      if (refused_over_t2_ >= options_.surgery.patience) {
        throw SolverError(stage + " (surgery): " + std::to_string(d) + " degenerate faces (" +
                          to_string(found.criterion) + "), more than t2 = " + std::to_string(options_.surgery.t2) +
                          " for " + std::to_string(options_.surgery.patience) +
                          " steps, and removing them would not lower the genus " + std::to_string(g) +
                          ": a flow singularity the surgery heuristic cannot resolve");
      }
      return;
    }
    refused_over_t2_ = 0;
    t.reset();
    surface_ = std::move(r.surface);
    remesh_surface(stage + " (after surgery)");
    record_surgery(d, to_string(found.criterion), r, stage);
  }

  /// The degenerate faces by the surgery criterion; an SDF fallback is counted and its warning kept once.
  DegenerateFaces degenerate_faces(const SurfaceMesh& surface) {
    DegenerateFaces found = find_degenerate_faces(surface, options_.surgery, interrupter_);
    if (!found.warning.empty()) {
      stats_.add_count("sdf_fallbacks", 1);
      if (std::find(warnings_.begin(), warnings_.end(), found.warning) == warnings_.end()) {
        warnings_.push_back(found.warning);
      }
    }
    return found;
  }

  /// Records a surgery whose surface surface_ now holds, remeshed (the filled patches have the density of their
  /// rims and fairing leaves them smooth but uneven: the remesher restores the leaf's uniform resolution), and
  /// rebuilds the tets on the new topology.
  void record_surgery(int count, const std::string& criterion, const SurgeryResult& r, const std::string& stage) {
    SurgeryEvent e;
    e.step = step_;
    e.degenerate_faces = count;
    e.faces_removed = r.faces_removed;
    e.holes = r.holes;
    e.genus_before = r.genus_before;
    e.genus_after = r.genus_after;
    e.criterion = criterion;
    surgeries_.push_back(e);
    stats_.add_count("surgeries", 1);
    rule_.reset();  // a new surface: its counts do not continue the old sequence
    stats_.add_count("regenerations", 1);
    regenerate(stage + " (tet meshing after surgery)");
  }

  void record_sizes() {
    stats_.counts["tets"] = double(potential_.mesh().tets.size());
    stats_.counts["tet_vertices"] = double(potential_.mesh().vertices.size());
    stats_.counts["tet_boundary_vertices"] = double(potential_.boundary().size());
    stats_.counts["surface_vertices"] = double(surface_.vertices.size());
    stats_.counts["surface_faces"] = double(surface_.faces.size());
    stats_.counts["tets_max"] = std::max(stats_.counts["tets_max"], stats_.counts["tets"]);
  }

  FemOptions options_;
  Stats stats_;
  SurfaceMesh surface_;
  detail::TetPotential potential_;
  double mu_ = 0.0;  ///< Eq. 16's eigenvalue; 0 when the term is below round-off (skipped)
  double edge_scale_ = 0.0;
  int target_faces_ = 0;
  int step_ = 0;
  int tet_age_ = 0;
  Interrupter* interrupter_ = nullptr;  ///< the caller's, for the long CGAL calls of the current step
  SurgeryRule rule_;
  int refused_over_t2_ = 0;  ///< consecutive refused removals with d > t2
  std::vector<SurgeryEvent> surgeries_;
  std::vector<std::string> warnings_;
  /// What save() keeps; the tets are rebuilt on restore instead (their factorization is not copied).
  struct Saved {
    SurfaceMesh surface;
    int step = 0;
    SurgeryRule rule{0, 1};
    int refused_over_t2 = 0;
    std::size_t surgeries = 0, warnings = 0;
  };
  Saved saved_;
};

}  // namespace

detail::TetMeshingParams detail::tet_meshing_params(const FemOptions& options, const SurfaceMesh& surface,
                                                    double edge_scale) {
  TetMeshingParams params;
  params.edge_scale = edge_scale;
  params.facet_size = options.tet_facet_size;
  params.facet_distance = options.tet_facet_distance;
  params.facet_angle = options.tet_facet_angle;
  params.cell_radius_edge_ratio = options.tet_cell_radius_edge_ratio;
  params.cell_size = options.tet_cell_size;
  // Inside, sizes stop shrinking at the closest surface point: the source side needs no finer cells.
  params.min_radius = std::numeric_limits<double>::infinity();
  for (const Vec3& p : surface.vertices) params.min_radius = std::min(params.min_radius, p.norm());
  params.seed = options.mesh_seed;
  params.max_vertices = options.tet_max_vertices;
  return params;
}

std::unique_ptr<FlowBackend> make_fem_backend(const FemOptions& options) {
  return std::make_unique<FemBackend>(options);
}

}  // namespace foliate
