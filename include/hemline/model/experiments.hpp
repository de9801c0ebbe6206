// The constraint experiments of thesis 5.2 (Figures 5.2 and 5.3), as reproducible functions shared
// by the tests and `hemline model experiments`.
#pragma once

#include <string>
#include <vector>

#include "hemline/model/abcm.hpp"

namespace hemline::model {

struct ExperimentResult {
  std::string name;
  std::vector<Vec3> before, after;
  double writhe_before = 0, writhe_after = 0;
  double planarity_rms_before = 0,
         planarity_rms_after = 0;                    ///< RMS distance to the best-fit plane (m)
  double min_angle_before = 0, min_angle_after = 0;  ///< smallest internal angle (rad)
  double mean_angle_before = 0, mean_angle_after = 0;
  double target_angle = 0;  ///< φ of the smoothness constraint (rad), if any
  double length_before = 0, length_after = 0;
  int iterations = 0;
};

/// Figure 5.2: a rectangular ABCM (20 cm × 10 cm, 1 cm spacing) under distance and smoothness
/// constraints with k_smooth = 0.8.
ExperimentResult smoothness_experiment(int iterations = 200);

/// The coiled loop of Figure 5.3(a): a (1, 2) torus-type unknot of `points` points, tube radius
/// chosen by bisection so that its writhe is `writhe` (0.74 in the thesis); its arc length is
/// 0.82 m for 50 points.
std::vector<Vec3> coiled_loop(double writhe = 0.74, int points = 50);

/// The choices Figure 5.3 leaves open. The thesis gives c_s = 1 for (b)'s writhe constraint and
/// c_s = 0.75 / 0.05 for (d)'s writhe and planarity, says that (d)'s planarity is "significantly
/// lower" than usual ("decrease the stiffness … during uncoiling"), and gives neither (c)'s
/// planarity stiffness, k_plan nor the coil's geometry.
struct EntanglementOptions {
  /// (c)'s planarity stiffness: 1, stiffer than (d)'s, is the thesis's reading (Wr 0.74 → 0.98
  /// in the thesis); 0.05, (d)'s, was hemline's earlier choice.
  double c_plan_c = 1.0;
  double k_plan = 0.85;  ///< the planarity parameter of eq. 5.26 (not given)
  int coil_points = 50;  ///< points of the coil (not given)
  /// @throws InvalidArgument for a stiffness outside (0, 1], k_plan outside [0, 1] or fewer than
  ///   8 points.
  void validate() const;
};

/// Figure 5.3(b)–(d): the coiled loop under (b) the writhe constraint (d_writhe = 0.5, c_s = 1),
/// (c) planarity alone (k_plan, c_s = c_plan_c), (d) writhe (d_writhe = 0, c_s = 0.75) plus
/// planarity (c_s = 0.05); distance constraints keep the arc length in all three.
std::vector<ExperimentResult> entanglement_experiments(int iterations = 200,
                                                       const EntanglementOptions& options = {});

/// Internal angles of a closed loop (rad).
std::vector<double> internal_angles(const std::vector<Vec3>& loop);
/// RMS distance of the points to the plane through their mean with the area-vector normal.
double planarity_rms(const std::vector<Vec3>& loop);

}  // namespace hemline::model
