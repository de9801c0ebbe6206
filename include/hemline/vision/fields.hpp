// The vision options' fields by name, for records and overrides (e.g. a study's settings JSON):
// visit_fields(options, v) calls v(name, member) for each member in a fixed order; `options` may
// be const. One list per struct, so that a record writer and an override reader never disagree.
#pragma once

#include "hemline/vision/corners.hpp"
#include "hemline/vision/depth_edges.hpp"
#include "hemline/vision/plane.hpp"
#include "hemline/vision/segmentation.hpp"

namespace hemline::vision {

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, DepthEdgeOptions>
void visit_fields(O& o, V&& v) {
  v("median", o.median);
  v("normal_range", o.normal_range);
  v("angle_range", o.angle_range);
  v("threshold", o.threshold);
  v("jump_factor", o.jump_factor);
  v("threads", o.threads);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, CssOptions>
void visit_fields(O& o, V&& v) {
  v("sigma", o.sigma);
  v("threshold_ratio", o.threshold_ratio);
  v("max_angle_deg", o.max_angle_deg);
  v("min_curvature", o.min_curvature);
  v("angle_support", o.angle_support);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, Plane>
void visit_fields(O& o, V&& v) {
  v("normal", o.normal);
  v("d", o.d);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, PlaneFitOptions>
void visit_fields(O& o, V&& v) {
  v("inlier_threshold_m", o.inlier_threshold_m);
  v("iterations", o.iterations);
  v("score_samples", o.score_samples);
  v("refinements", o.refinements);
  v("seed", o.seed);
  v("orient_towards", o.orient_towards);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, HybridSegmentationOptions>
void visit_fields(O& o, V&& v) {
  v("cut_height_m", o.cut_height_m);
  v("grabcut", o.grabcut);
  v("iterations", o.iterations);
  v("band_px", o.band_px);
  v("margin_px", o.margin_px);
  v("scale", o.scale);
}

}  // namespace hemline::vision
