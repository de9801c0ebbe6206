// The semantic point-cloud filter (thesis 4.1.2, Listing 4.3): primitives are sorted into groups by
// regex, every point's group memberships are computed once, then the actions are applied in
// document order.
//
// Two implementations with identical results:
//   apply_filter            culls primitives against the bounds of 8 × 8-pixel tiles (or
//                           64-point runs of an unorganized cloud) in two levels, classifies whole
//                           tiles as inside/outside where it can, tests points only where a
//                           primitive's boundary crosses a tile, and runs tiles on all cores
//                           (OpenMP).
//   apply_filter_reference  the plain serial loop over points × primitives (the thesis's "not
//                           parallelized" row, and the oracle of the property tests).
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <vector>

#include "hemline/core/cloud.hpp"
#include "hemline/core/image.hpp"
#include "hemline/filter/config.hpp"
#include "hemline/robot/primitive.hpp"

namespace hemline::filter {

/// Primitives sorted into the configuration's groups.
struct GroupAssignment {
  std::vector<int> group_of;           ///< per primitive: group index or −1 (unmatched)
  std::vector<std::string> unmatched;  ///< descriptions of primitives in no group
  std::vector<std::size_t> primitives_per_group;
};

/// Matches every primitive's description against the group regexes (whole-string match).
/// @throws InvalidArgument if a primitive matches two groups (naming it and both groups) or a
/// primitive is invalid.
GroupAssignment assign_groups(const FilterConfig& config,
                              std::span<const robot::Primitive> primitives);

struct ActionCount {
  std::string action;      ///< element name, e.g. "remove"
  int line = 0;            ///< line in the configuration
  std::size_t points = 0;  ///< points the action applied to
};

struct FilterResult {
  std::vector<ActionCount> actions;           ///< in document order
  std::vector<std::size_t> points_per_group;  ///< points inside each group (input cloud)
  std::vector<std::string> group_ids;
  std::vector<std::string> unmatched_primitives;
  std::size_t input_points = 0;
  std::size_t output_points = 0;
  bool organized_output = false;
};

struct FilterOptions {
  int threads = 0;  ///< 0 = all cores (OMP default); 1 = serial
};

/// Filters `cloud` in place. `depth` (optional) is the source depth image, the same size as the
/// input cloud, written by `<filterdepthimg>`. @throws InvalidArgument for an empty cloud,
/// inconsistent channels, a depth image of another size (or missing when `<filterdepthimg>` is
/// used), invalid primitives or overlapping groups — before anything is changed.
FilterResult apply_filter(const FilterConfig& config, std::span<const robot::Primitive> primitives,
                          OrganizedCloud& cloud, DepthImage* depth = nullptr,
                          const FilterOptions& options = {});

/// The serial brute-force implementation (same contract and results).
FilterResult apply_filter_reference(const FilterConfig& config,
                                    std::span<const robot::Primitive> primitives,
                                    OrganizedCloud& cloud, DepthImage* depth = nullptr);

}  // namespace hemline::filter
