// The models a spread-garment detection initialises (thesis 5.3.1, Fig. 5.7): one ABCM per
// opening on its 1 cm boundary rectangle (points 1 cm apart), and the Active Skeleton Model whose
// branches run from the deformed template skeleton's centre to the openings, attached to their
// ABCMs (connectedness + alignment).
#pragma once

#include <vector>

#include "hemline/detect/spread.hpp"
#include "hemline/model/abcm.hpp"

namespace hemline::detect {

struct InitialModels {
  model::ConstraintSystem system;
  std::vector<model::Abcm> abcms;  ///< in the detection's opening order
  model::Skeleton skeleton;
};

/// Each ABCM is oriented by the model's right-hand rule — looking into the opening (from outside
/// the garment) its points run clockwise, so its area vector points into the garment (towards
/// the skeleton centre). Branches get a point every `branch_spacing_m` (at least their end).
/// @throws InvalidArgument if the detection's status is not Ok, or for invalid parameters.
InitialModels initial_models(const SpreadDetection& d, const model::AbcmParams& abcm = {},
                             const model::SkeletonParams& skeleton = {},
                             double branch_spacing_m = 0.05);

}  // namespace hemline::detect
