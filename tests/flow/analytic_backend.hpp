#pragma once
// The flow tests' analytic backend (tests/flow), whose shape is known in closed form as a function of the
// injected volume, so the driver can be checked exactly, independently of either real backend; and an
// interrupter that stops after a given number of polls.
#include <array>
#include <cmath>
#include <limits>

#include "foliate/core/errors.hpp"
#include "foliate/flow/backend.hpp"
#include "foliate/mesh/measures.hpp"
#include "foliate/mesh/shapes.hpp"

namespace foliate::test {

// An ellipsoid about the origin with volume V(t) = V0 + injected and semi-axes R (1 + e_i (R0/R)^4): the
// degree-2 decay rate of a perturbed sphere (method notes, section 3). Optionally fails at a given step, or
// folds (StepRejected) on every try that injects more than `fold_above`.
class AnalyticBackend : public FlowBackend {
 public:
  explicit AnalyticBackend(Vec3 eccentricity, int fail_at = -1,
                           double fold_above = std::numeric_limits<double>::infinity())
      : e_(eccentricity), fail_at_(fail_at), fold_above_(fold_above) {}
  std::string name() const override { return "analytic"; }
  void initialize(const SurfaceMesh& boundary, Interrupter&) override {
    r0_ = std::cbrt(3 * enclosed_volume(boundary) / (4 * M_PI));
    r_ = r0_;
    steps_ = 0;
  }
  void advance(double q, double dtau, Interrupter& interrupter) override {
    check_interrupt(interrupter, "analytic step");
    stats_.add_count("advance", 1);
    if (++steps_ == fail_at_) throw SolverError("analytic backend: planned failure");
    if (std::abs(q) * dtau > fold_above_) throw StepRejected("analytic backend: the front folded");
    r_ = std::cbrt(r_ * r_ * r_ + 3 * std::abs(q) * dtau / (4 * M_PI));
  }
  void save() override { saved_ = {r_, double(steps_)}; }
  void restore() override {
    r_ = saved_[0];
    steps_ = int(saved_[1]);
  }
  SurfaceMesh free_surface() const override {
    const double k = std::pow(r0_ / r_, 4);
    return make_ellipsoid(r_ * (Vec3::Ones() + k * e_), 3);
  }
  const Stats& stats() const override { return stats_; }
  std::map<std::string, double> option_values() const override { return {{"fail_at", double(fail_at_)}}; }
  void write_state(StateWriter& w) const override {
    for (double v : {r0_, r_}) w.put(v);
    w.put(steps_);
    w.put(stats_);
  }
  void read_state(StateReader& r, Interrupter&) override {
    for (double* v : {&r0_, &r_}) r.get(*v);
    r.get(steps_);
    r.get(stats_);
  }

 private:
  Vec3 e_;
  int fail_at_;
  double fold_above_;
  double r0_ = 1, r_ = 1;
  int steps_ = 0;
  std::array<double, 2> saved_{1, 0};
  Stats stats_;
};

}  // namespace foliate::test
