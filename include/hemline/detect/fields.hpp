// The detectors' and grasps' options by name, for records and overrides (a study's settings
// JSON, Python keyword settings): visit_fields(options, v) calls v(name, member) for each member
// in a fixed order (nested option structs as members: the visitor recurses through their own
// visit_fields); `options` may be const.
#pragma once

#include <type_traits>

#include "hemline/detect/grasp.hpp"
#include "hemline/detect/held.hpp"
#include "hemline/detect/spread.hpp"
#include "hemline/vision/fields.hpp"

namespace hemline::detect {

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, HeldOptions>
void visit_fields(O& o, V&& v) {
  v("edges", o.edges);
  v("extra_edges", o.extra_edges);
  v("roi", o.roi);
  v("max_depth_m", o.max_depth_m);
  v("expected_length_m", o.expected_length_m);
  v("length_tolerance", o.length_tolerance);
  v("search_radius", o.search_radius);
  v("depth_radius", o.depth_radius);
  v("side_offset", o.side_offset);
  v("min_convex_ratio", o.min_convex_ratio);
  v("length_weight", o.length_weight);
  v("min_cycle_px", o.min_cycle_px);
  v("min_facing", o.min_facing);
  v("close_gaps_px", o.close_gaps_px);
  v("fill_holes_px", o.fill_holes_px);
  v("prefilter_min_edge_px", o.prefilter_min_edge_px);
  v("prefilter_min_ratio", o.prefilter_min_ratio);
  v("max_cycles", o.limits.max_cycles);
  v("max_paths", o.limits.max_paths);
  v("abcm_spacing_m", o.abcm_spacing_m);
  v("corners", o.corners);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, InitialGraspOptions>
void visit_fields(O& o, V&& v) {
  v("up", o.up);
  v("left", o.left);
  v("line_distance_m", o.line_distance_m);
  v("line_offset", o.line_offset);
  v("pre_grasp_m", o.pre_grasp_m);
  v("grasp_depth_m", o.grasp_depth_m);
  v("opening_end", o.opening_end);
  v("end_fraction", o.end_fraction);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, BoundaryGraspOptions>
void visit_fields(O& o, V&& v) {
  v("segment_length_m", o.segment_length_m);
  v("alpha_curv", o.alpha_curv);
  v("alpha_dist", o.alpha_dist);
  v("alpha_orient", o.alpha_orient);
  v("grasp_distance_m", o.grasp_distance_m);
  v("max_approach_tilt_deg", o.max_approach_tilt_deg);
  v("up", o.up);
  v("plane_inlier_m", o.plane_inlier_m);
  v("plane_iterations", o.plane_iterations);
  v("seed", o.seed);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, TemplateOpening>
void visit_fields(O& o, V&& v) {
  v("name", o.name);
  v("from", o.from);
  v("to", o.to);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, GarmentTemplate>
void visit_fields(O& o, V&& v) {
  v("category", o.category);
  v("polygon", o.polygon);
  v("openings", o.openings);
  v("skeleton_center", o.skeleton_center);
  v("skeleton_ends", o.skeleton_ends);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, OpeningSearchOptions>
void visit_fields(O& o, V&& v) {
  v("outlying_threshold", o.outlying_threshold);
  v("inlying_threshold", o.inlying_threshold);
  v("alpha_arc", o.alpha_arc);
  v("alpha_dist", o.alpha_dist);
  v("alpha_orient", o.alpha_orient);
  v("alpha_length", o.alpha_length);
}

template <class O, class V>
requires std::is_same_v<std::remove_const_t<O>, SpreadDetectorOptions>
void visit_fields(O& o, V&& v) {
  v("edge_height", o.edge_height);
  v("templates", o.templates);
  v("table", o.table);
  v("plane_fit", o.plane_fit);
  v("segmentation", o.segmentation);
  v("contour_spacing_m", o.contour_spacing_m);
  v("corners", o.corners);
  v("refine_corners", o.refine_corners);
  v("openings", o.openings);
  v("max_match_distance", o.max_match_distance);
  v("min_garment_px", o.min_garment_px);
  v("second_garment_fraction", o.second_garment_fraction);
  v("boundary_height_m", o.boundary_height_m);
  v("abcm_spacing_m", o.abcm_spacing_m);
}

}  // namespace hemline::detect
