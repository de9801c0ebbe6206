// The cap-on-head task of thesis 6.3 in the simulator (sim::Cloth), and its three outcomes
// (6.3.1, 6.3.3):
//   early failure      a grasp slipped while the cap was pulled over the head;
//   failure at release the cap did not stay firmly after release and a firmness test;
//   success            otherwise.
//
// Scene (documented, every number a parameter): an ellipsoid head (u lateral, v back → front,
// w up; centre at the origin) standing on a table (a plane at its lowest point, z = −c, so that a
// cap that slides off lies on it) and a generated knit cap hanging upright above it, its rim held
// at four points (the two lateral corners of the pattern and the middles of the front and back
// panels — two hands with the thumbs inside the cap, holding the rim open). In `open_time` the four
// points move to an ellipse `margin` outside the head's cross-section, `lift` above the crown;
// in `pull_time` they move straight down by `lift + pull_depth` (the rim ends `pull_depth` below
// the crown). Then the grasps open, the cap settles for `settle_time`, and the firmness test tilts
// gravity by `tilt` (about the lateral axis, towards the face) for `tilt_time`. The cap is firm if
// afterwards its rim centroid is at least `min_rim_depth` below the crown and a cap particle is
// within `crown_gap` of the crown.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "hemline/task/runner.hpp"

namespace hemline::task {

enum class CapOutcome { Success, EarlyFailure, FailureAtRelease };
const char* to_string(CapOutcome o);

struct CapTaskSettings {
  Eigen::Vector3d head_radii{0.075, 0.09, 0.1};  ///< a (lateral), b (back–front), c (up), m
  double spacing = 0.01;                         ///< cap particle spacing (m)
  double grip_force = 5.0;                       ///< max holding force per grasp (N)
  double friction = 0.7;                         ///< μ_s cap–head (μ_k = 0.8 μ_s)
  double pull_depth = 0.085;                     ///< rim depth below the crown at the end (m)
  double margin = 0.008;                         ///< rim ellipse outside the head (m)
  double lift = 0.03;                            ///< rim height above the crown while opening
  double open_time = 0.6, pull_time = 1.4, settle_time = 1.0, tilt_time = 1.0;  ///< s
  double tilt = 0.5;            ///< firmness-test tilt of gravity (rad)
  double min_rim_depth = 0.04;  ///< firm: rim centroid this far below the crown
  double crown_gap = 0.03;      ///< firm: a particle this close to the crown
  int substeps = 8;
};

struct CapEpisode {
  CapOutcome outcome = CapOutcome::FailureAtRelease;
  double slip_time = -1;       ///< s into the pull when a grasp slipped (early failure), else −1
  double rim_depth = 0;        ///< crown z − rim centroid z after the firmness test (m)
  double crown_gap = 0;        ///< nearest cap particle to the crown after the test (m)
  double max_grasp_force = 0;  ///< largest holding force of any grasp during the pull (N)
  double max_strain = 0;       ///< largest strain during the pull
};

/// The settings of episode k of a random batch: grip ∈ [0.2, 6] N, friction ∈ [0.05, 1.0],
/// pull depth ∈ [0.02, 0.11] m drawn from (seed, k); the phases are stretched to 7 simulated
/// seconds (open 0.6, pull 2.4, settle 2.0, tilt 2.0 s).
CapTaskSettings random_cap_settings(std::uint64_t seed, int k);
/// The batch's definition (the ranges and phases above, the seed), by name: its settings record.
std::string cap_batch_settings_json(std::uint64_t seed);

/// Every setting by name.
std::string to_json(const CapTaskSettings& s);
/// {"outcome", "slip_time_s", "rim_depth_m", "crown_gap_m", "max_grasp_force_n", "max_strain"}.
std::string to_json(const CapEpisode& e);

/// A random batch through the study runner: episode k with random_cap_settings(seed, k); each
/// record holds the episode (to_json) and its settings (grip_n, friction, pull_depth_m).
StudyRun run_cap_study(std::uint64_t seed, int episodes, const StudyOptions& options);

struct CapSummary {
  int episodes = 0, errors = 0;
  std::map<std::string, int> outcomes;  ///< outcome name → episodes
};
CapSummary summarize_cap(const StudyRun& run);
/// The batch as CSV, one line per episode in order: episode, seed, grip_n, friction,
/// pull_depth_m, outcome, slip_time_s, rim_depth_m, crown_gap_m, max_grasp_force_n, max_strain
/// (episodes that threw are left out).
std::string cap_episodes_csv(std::uint64_t seed, const StudyRun& run);

/// Runs one episode (deterministic).
/// @throws InvalidArgument on non-positive radii, times, spacing or grip, friction < 0.
CapEpisode run_cap_on_head(const CapTaskSettings& settings);

}  // namespace hemline::task
