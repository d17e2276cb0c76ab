#pragma once
// Volume moments of the solid bounded by a closed triangle mesh, by the divergence theorem
// (signed tetrahedra to the origin). Method notes, section 3: for the exact Hele-Shaw flow with the source at
// the origin, the first moments and the five traceless quadratic moments are constant in time (Richardson).
#include <array>

#include "foliate/mesh/surface_mesh.hpp"

namespace foliate {

struct VolumeMoments {
  double volume = 0.0;                 ///< integral of 1
  Vec3 first = Vec3::Zero();           ///< integral of x, y, z
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();  ///< integral of x_i x_j

  /// The five traceless harmonic quadratics: x^2 - y^2, y^2 - z^2, xy, yz, zx.
  std::array<double, 5> traceless() const;
};

VolumeMoments volume_moments(const SurfaceMesh& mesh);

/// Dimensionless drift of the first moment between two states: |m1(t) - m1(0)| / vol(t)^(4/3).
double first_moment_drift(const VolumeMoments& initial, const VolumeMoments& current);

/// Dimensionless drift of the traceless quadratic moments: max_k |q_k(t) - q_k(0)| / vol(t)^(5/3).
double quadratic_moment_drift(const VolumeMoments& initial, const VolumeMoments& current);

}  // namespace foliate
