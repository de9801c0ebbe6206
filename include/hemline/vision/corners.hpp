// Corners of closed planar curves: the curvature-scale-space detector of He & Yung 2004 (thesis
// 4.2.2, ref. [129]) — curvature at one low scale, every curvature maximum a candidate, an
// adaptive threshold over each candidate's region of support (ROS: up to the neighbouring
// curvature minima), and an angle test that drops round and false corners.
#pragma once

#include <Eigen/Core>
#include <vector>

namespace hemline::vision {

struct CssOptions {
  /// Gaussian scale in samples of the (uniformly resampled) curve; He & Yung use σ = 3.
  double sigma = 3.0;
  /// A candidate must reach `threshold_ratio` × the mean |κ| of its ROS (He & Yung: C = 1.5).
  double threshold_ratio = 1.5;
  /// Corners whose angle exceeds this are dropped (He & Yung: 162°).
  double max_angle_deg = 162.0;
  /// Absolute floor on |κ| (1 / curve units; 0 = none). He & Yung's code has no absolute floor.
  double min_curvature = 0.0;
  /// Samples per arm used to measure a corner's angle (not capped by the ROS, see corners.cpp).
  int angle_support = 8;
  void validate(const char* who) const;
};

/// Uniform resampling of a closed curve (last point joins the first) at `spacing` along its
/// length; at least 8 samples. @throws InvalidArgument for fewer than 3 points, non-finite
/// points, spacing ≤ 0 or a zero-length curve.
std::vector<Eigen::Vector2d> resample_closed(const std::vector<Eigen::Vector2d>& curve,
                                             double spacing);

/// Curvature κ of a closed, uniformly sampled curve at scale σ (samples), by circular
/// convolution with Gaussian derivatives (signed: > 0 for left turns).
std::vector<double> curvature(const std::vector<Eigen::Vector2d>& curve, double sigma);

/// Indices of the corners of a closed, uniformly sampled curve, in curve order.
/// @throws InvalidArgument for fewer than 8 points, non-finite points or invalid options.
std::vector<int> css_corners(const std::vector<Eigen::Vector2d>& curve,
                             const CssOptions& options = {});

/// Corners refined to the intersection of lines fitted (total least squares) to the curve
/// between neighbouring corners, leaving out `skip` samples next to each corner (where the
/// curve rounds off). A corner keeps its curve position when an arm has fewer than 3 samples
/// left or the two lines meet at more than `max_angle_deg` (nearly straight) or farther than
/// `max_shift` from it.
std::vector<Eigen::Vector2d> refine_corners(const std::vector<Eigen::Vector2d>& curve,
                                            const std::vector<int>& corners, int skip,
                                            double max_angle_deg, double max_shift);

/// The polygon of a closed, uniformly sampled curve: its CSS corners, refined by refine_corners
/// (3σ samples left out per arm, angle limit options.max_angle_deg, at most `max_shift`) when
/// `refine` is true, else the corner samples themselves.
std::vector<Eigen::Vector2d> corner_polygon(const std::vector<Eigen::Vector2d>& curve,
                                            const CssOptions& options, bool refine,
                                            double max_shift);

}  // namespace hemline::vision
