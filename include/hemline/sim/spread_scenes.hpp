// The simulated test set of spread garments (thesis 4.2.3, Table 4.2, made larger): leg warmers,
// pants and sweaters of three sizes/shapes each, in four poses, on the black and on the
// multicoloured table, seen from above by the virtual Kinect — 72 scenes — and their
// ground-truth openings (the contact line of each opening with the table).
#pragma once

#include <string>
#include <vector>

#include "hemline/sim/scene.hpp"
#include "hemline/sim/workcell.hpp"

namespace hemline::sim {

struct SpreadScene {
  std::string id;        ///< e.g. "pants-size1-pose2-black"
  std::string category;  ///< "leg_warmer", "pants", "sweater"
  std::string table;     ///< "black" or "multicoloured"
  int size = 0, pose = 0;
  double drop_height = 0;  ///< > 0: dropped and settled (deformed), see spread_test_set
  SceneDescription scene;
};

/// The 72 flat scenes; with `deformed_drop_m` > 0, each garment is instead dropped from that
/// height and settles for `settle_s` seconds before the capture (moderate deformation).
std::vector<SpreadScene> spread_test_set(double deformed_drop_m = 0.0);

struct TruthOpening {
  std::string name;
  Eigen::Vector3d a, b;  ///< ends of the opening's projection onto the table (z = 0)
};

/// Ground truth of garment `index` of a workcell now: each opening loop's particles projected
/// onto the table; its ends are the extreme particles along their principal direction.
std::vector<TruthOpening> spread_truth(const Workcell& w, std::size_t index = 0);

}  // namespace hemline::sim
