// Mesh topology for the simulator and for ground truth: welding coincident vertices, the edges of a
// triangle mesh with their incident triangles, and the boundary loops (a garment's openings).
#pragma once

#include <array>
#include <vector>

#include "hemline/core/mesh.hpp"

namespace hemline::sim {

/// Merges vertices closer than `tolerance` (metres; grid hashing, the lowest index survives) and
/// drops triangles that become degenerate. Normals and colours of merged vertices are those of the
/// survivor.
/// @throws InvalidArgument if tolerance < 0 or the mesh is invalid.
TriangleMesh weld_vertices(const TriangleMesh& mesh, double tolerance);

struct MeshEdge {
  int a = 0, b = 0;                      ///< vertex indices, a < b
  std::array<int, 2> triangles{-1, -1};  ///< incident triangles (second −1 on a boundary edge)
};

/// Unique edges of a mesh.
/// @throws InvalidArgument (naming the edge and triangles) if an edge has more than two incident
///   triangles (non-manifold), or a triangle repeats a vertex or has zero area.
std::vector<MeshEdge> mesh_edges(const TriangleMesh& mesh);

/// Boundary loops: closed vertex chains along edges with one incident triangle, each oriented as
/// its triangles' edges run, longest first.
/// @throws InvalidArgument as mesh_edges, or if a vertex has more than two boundary edges
///   (a non-manifold vertex where two openings touch).
std::vector<std::vector<int>> boundary_loops(const TriangleMesh& mesh);

}  // namespace hemline::sim
