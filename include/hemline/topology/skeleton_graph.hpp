// The skeleton multigraph of a thinned edge image (thesis 4.3.2, Fig. 4.11(e)): junctions
// (pixels whose set neighbours form three or more separate runs around them; touching junction
// pixels merged into one vertex) are vertices, the pixel branches between them are edges;
// branches that end freely are dropped (they cannot be on a cycle); a closed curve without
// junctions becomes a single vertex with a loop edge. Parallel edges are kept.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "hemline/core/image.hpp"
#include "hemline/topology/cycles.hpp"

namespace hemline::topology {

struct SkeletonGraph {
  struct Vertex {
    std::vector<Eigen::Vector2i> pixels;  ///< (u, v) of its junction pixels
  };
  struct Edge {
    int a = 0, b = 0;
    std::vector<Eigen::Vector2i> path;  ///< branch pixels from a's side to b's (no vertex pixels)
  };
  std::vector<Vertex> vertices;
  std::vector<Edge> edges;
  /// The edges as the cycle search takes them.
  std::vector<MultigraphEdge> multigraph() const;
  /// The pixels of a cycle (edge ids in order, as simple_cycles returns them), closed.
  std::vector<Eigen::Vector2i> cycle_pixels(const std::vector<int>& cycle) const;
};

/// @param thinned  a one-pixel-wide skeleton (e.g. vision::zhang_suen_thinning), non-zero = set
SkeletonGraph skeleton_graph(const BinaryImage& thinned);

}  // namespace hemline::topology
