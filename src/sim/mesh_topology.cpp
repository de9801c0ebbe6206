#include "hemline/sim/mesh_topology.hpp"

#include <algorithm>
#include <cmath>
#include <unordered_map>

#include "hemline/core/error.hpp"

namespace hemline::sim {

namespace {

std::uint64_t pair_key(int a, int b) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) |
         static_cast<std::uint32_t>(b);
}

}  // namespace

TriangleMesh weld_vertices(const TriangleMesh& mesh, double tolerance) {
  require(std::isfinite(tolerance) && tolerance >= 0, "weld_vertices: tolerance = ", tolerance,
          " must be finite and >= 0");
  mesh.validate("weld_vertices");
  const std::size_t n = mesh.vertices.size();
  std::vector<int> remap(n);
  TriangleMesh out;
  const double cell = tolerance > 0 ? tolerance : 1.0;
  struct CellHash {
    std::size_t operator()(const Eigen::Vector3i& c) const {
      return static_cast<std::size_t>(c.x()) * 73856093u ^
             static_cast<std::size_t>(c.y()) * 19349663u ^
             static_cast<std::size_t>(c.z()) * 83492791u;
    }
  };
  std::unordered_map<Eigen::Vector3i, std::vector<int>, CellHash> grid;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = mesh.vertices[i];
    const Eigen::Vector3i c = (p / cell).array().floor().cast<int>();
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = grid.find(c + Eigen::Vector3i(dx, dy, dz));
          if (it == grid.end()) continue;
          for (const int j : it->second)
            if ((out.vertices[j] - p).norm() <= tolerance) {
              found = j;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int>(out.vertices.size());
      out.vertices.push_back(p);
      if (!mesh.normals.empty()) out.normals.push_back(mesh.normals[i]);
      if (!mesh.colors.empty()) out.colors.push_back(mesh.colors[i]);
      grid[c].push_back(found);
    }
    remap[i] = found;
  }
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3i r(remap[t[0]], remap[t[1]], remap[t[2]]);
    if (r[0] == r[1] || r[1] == r[2] || r[0] == r[2]) continue;
    out.triangles.push_back(r);
  }
  return out;
}

std::vector<MeshEdge> mesh_edges(const TriangleMesh& mesh) {
  mesh.validate("mesh_edges");
  std::vector<MeshEdge> edges;
  std::unordered_map<std::uint64_t, int> index;
  index.reserve(mesh.triangles.size() * 2);
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    require(tri[0] != tri[1] && tri[1] != tri[2] && tri[0] != tri[2], "mesh: triangle ", t,
            " repeats a vertex (", tri[0], ", ", tri[1], ", ", tri[2], ")");
    const Eigen::Vector3d& p0 = mesh.vertices[tri[0]];
    const double area = (mesh.vertices[tri[1]] - p0).cross(mesh.vertices[tri[2]] - p0).norm();
    require(area > 0, "mesh: triangle ", t, " has zero area (degenerate)");
    for (int k = 0; k < 3; ++k) {
      const int a = std::min(tri[k], tri[(k + 1) % 3]), b = std::max(tri[k], tri[(k + 1) % 3]);
      const auto [it, inserted] = index.emplace(pair_key(a, b), static_cast<int>(edges.size()));
      if (inserted) {
        edges.push_back({a, b, {static_cast<int>(t), -1}});
      } else {
        MeshEdge& e = edges[it->second];
        require(e.triangles[1] < 0, "mesh: edge (", a, ", ", b, ") has more than two triangles (",
                e.triangles[0], ", ", e.triangles[1], ", ", t, "): non-manifold");
        e.triangles[1] = static_cast<int>(t);
      }
    }
  }
  return edges;
}

std::vector<std::vector<int>> boundary_loops(const TriangleMesh& mesh) {
  const auto edges = mesh_edges(mesh);
  // Directed boundary edges, oriented as in their triangle: next[a] = b.
  std::unordered_map<int, int> next;
  for (const auto& e : edges) {
    if (e.triangles[1] >= 0) continue;
    const auto& tri = mesh.triangles[e.triangles[0]];
    int from = e.a, to = e.b;
    for (int k = 0; k < 3; ++k)
      if (tri[k] == e.b && tri[(k + 1) % 3] == e.a) std::swap(from, to);
    require(next.emplace(from, to).second, "mesh: vertex ", from,
            " has more than two boundary edges (non-manifold vertex)");
  }
  std::vector<std::vector<int>> loops;
  std::unordered_map<int, char> used;
  std::vector<int> starts;
  for (const auto& [a, b] : next) starts.push_back(a);
  std::sort(starts.begin(), starts.end());
  for (const int s : starts) {
    if (used.count(s)) continue;
    std::vector<int> loop;
    int v = s;
    while (!used.count(v)) {
      used[v] = 1;
      loop.push_back(v);
      const auto it = next.find(v);
      require(it != next.end(), "mesh: boundary chain through vertex ", v, " does not close");
      v = it->second;
    }
    require(v == s, "mesh: boundary chain through vertex ", v, " is not a simple loop");
    loops.push_back(std::move(loop));
  }
  std::stable_sort(loops.begin(), loops.end(),
                   [](const auto& x, const auto& y) { return x.size() > y.size(); });
  return loops;
}

}  // namespace hemline::sim
