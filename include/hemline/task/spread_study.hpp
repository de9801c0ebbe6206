// The simulated test set of spread garments (thesis 4.2.3, Table 4.2, made larger): leg warmers,
// pants and sweaters of three sizes/shapes each, in four poses, on the black and on the
// multicoloured table, seen from above by the virtual Kinect — 72 scenes — and their
// ground-truth openings (the contact line of each opening with the table); and the study that
// detects each scene's garment (detect::detect_spread) and scores it (`hemline detect study`).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "hemline/detect/spread.hpp"
#include "hemline/sim/scene.hpp"
#include "hemline/sim/workcell.hpp"
#include "hemline/task/runner.hpp"

namespace hemline::task {

struct SpreadScene {
  std::string id;        ///< e.g. "pants-size1-pose2-black"
  std::string category;  ///< "leg_warmer", "pants", "sweater"
  std::string table;     ///< "black" or "multicoloured"
  int size = 0, pose = 0;
  double drop_height = 0;  ///< > 0: dropped and settled (deformed), see spread_test_set
  sim::SceneDescription scene;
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
std::vector<TruthOpening> spread_truth(const sim::Workcell& w, std::size_t index = 0);

struct SpreadStudyOptions {
  double drop_m = 0;      ///< > 0: the deformed set (spread_test_set's argument)
  double settle_s = 1.5;  ///< settling time after the drop
  detect::SpreadDetectorOptions detector;
  /// Pictures (OUT/figures/ID/…) of the first N scenes of each category and table and of every
  /// misclassified one; 0 = none.
  int figures = 1;
  StudyOptions run;
};

/// Detects the garment of every scene (scene k: Workcell seed k + 1, noise seed 1000 + k) and
/// scores it: each record {id, category, table, status, message, detected, correct, scores,
/// time_ms, errors: [{detected, truth, position_mm, length_mm, length_signed_mm,
/// orientation_deg}]} (errors of correctly classified scenes).
StudyRun run_spread_study(const SpreadStudyOptions& options);

/// Table 4.2's quantities per table ("black", "multicoloured").
struct SpreadTableSummary {
  struct Stat {
    double mean = 0, sd = 0;  ///< NaN when undefined
    int n = 0;
  };
  Stat position_mm, length_mm, orientation_deg;
  int correct = 0, scenes = 0;
  double median_time_ms = 0;
};
struct SpreadSummary {
  std::map<std::string, SpreadTableSummary> tables;
  int errors = 0;  ///< scenes whose run threw
};
SpreadSummary summarize_spread(const StudyRun& run);
/// results.json of `hemline detect study`: {"summary": {table: {...}}, "scenes": [records]}.
std::string to_json(const SpreadSummary& summary, const StudyRun& run);
/// table.md (Table 4.2's layout).
std::string to_markdown(const SpreadSummary& summary);

}  // namespace hemline::task
