#pragma once
// Leaf extraction (shared by both backends): a free surface in inverted coordinates becomes a leaf in
// original coordinates (paper, Section 1.2 step 4), and the driver's steps are thinned to N leaves.
#include <vector>

#include "foliate/flow/driver.hpp"
#include "foliate/inversion/inversion.hpp"

namespace foliate {

struct Leaf {
  int index = 0;                 ///< 0 is the input boundary; outermost to innermost
  int step = 0;                  ///< flow step that produced it
  double time = 0.0;
  double injected_volume = 0.0;  ///< inverted domain, integral of |Q| dt
  double inverted_volume = 0.0;  ///< enclosed by the free surface in inverted coordinates
  double volume = 0.0;           ///< enclosed by the leaf in original coordinates
  int genus = 0;
  SurfaceMesh mesh;              ///< original coordinates, outward-oriented
};

/// The leaf of one flow state: invert back and un-normalize (the orientation is kept: inversion.hpp).
Leaf extract_leaf(const FlowStep& step, const Frame& frame);

/// Indices into `steps` of `count` leaves spread evenly by enclosed original volume (FlowStep::original_volume:
/// the frame only scales it), first and last included (fewer when the run has fewer distinct steps). `count`
/// <= 0 keeps every step.
std::vector<int> select_leaf_steps(const std::vector<FlowStep>& steps, int count);

}  // namespace foliate
