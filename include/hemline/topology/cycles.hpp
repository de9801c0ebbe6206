// All simple cycles of a multigraph (loops and parallel edges allowed) by the path-graph
// reduction of Hanser, Jauffret & Kaufmann 1996 (thesis 4.3.2, ref. [135], Fig. 4.12): while
// vertices remain, one vertex v is removed (fewest distinct neighbours, then least degree; see
// cycles.cpp), and every pair of path-edges x–P₁–v and
// v–P₂–y whose paths meet only at v becomes the path-edge x–P₁–v–P₂–y; a path-edge that starts
// and ends at the same vertex is a simple cycle.
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace hemline::topology {

struct MultigraphEdge {
  int a = 0, b = 0;  ///< end vertices (a == b: a loop)
};

struct CycleLimits {
  std::size_t max_cycles = 100000;  ///< stop after this many cycles
  std::size_t max_paths = 1000000;  ///< stop if the path graph grows beyond this many edges
};

struct CycleSearch {
  /// Each cycle as the ids of its edges, in order around it.
  std::vector<std::vector<int>> cycles;
  bool complete = true;  ///< false if a limit stopped the search
  std::size_t largest_path_graph = 0;
};

/// @throws InvalidArgument for an edge whose vertex is not in [0, vertex_count).
CycleSearch simple_cycles(int vertex_count, const std::vector<MultigraphEdge>& edges,
                          const CycleLimits& limits = {});

/// Reference: depth-first enumeration from every vertex (exponential; for tests), each cycle as
/// its sorted edge ids.
std::vector<std::vector<int>> simple_cycles_brute_force(int vertex_count,
                                                        const std::vector<MultigraphEdge>& edges);

}  // namespace hemline::topology
