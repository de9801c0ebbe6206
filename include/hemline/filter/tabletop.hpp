// Tabletop and workspace primitives from a plane fit, for "Tabletop ∨ ¬Workspace" filtering
// (thesis 4.1.2, Example 1) on recorded data without a calibrated table.
#pragma once

#include "hemline/core/cloud.hpp"
#include "hemline/robot/primitive.hpp"
#include "hemline/vision/plane.hpp"

namespace hemline::filter {

struct TabletopOptions {
  vision::PlaneFitOptions plane;         ///< the plane fit (RANSAC + least squares)
  double table_half_thickness_m = 0.01;  ///< the tabletop box spans ±this around the plane
  double workspace_height_m = 0.5;       ///< the workspace box rises this far above the plane
  double extent_percentile = 0.005;  ///< table extent: inlier coordinates between this and 1 − this
  double workspace_margin_m = 0.0;  ///< grows the workspace footprint beyond the table's
};

struct Tabletop {
  bool found = false;
  vision::PlaneFit fit;
  robot::Primitive tabletop;   ///< description "tabletop"
  robot::Primitive workspace;  ///< description "workspace"
};

/// Fits the dominant plane (normal oriented towards `up`, e.g. the camera direction), takes the
/// extent of its inliers in plane coordinates (robust percentiles), and returns a thin tabletop
/// box around the plane and a workspace box above it.
Tabletop tabletop_from_plane(const OrganizedCloud& cloud, const Eigen::Vector3d& up,
                             const TabletopOptions& options = {});

}  // namespace hemline::filter
