#include "hemline/topology/skeleton_graph.hpp"

#include <array>

#include "hemline/core/error.hpp"

namespace hemline::topology {
namespace {

// Ring N, NE, E, SE, S, SW, W, NW.
constexpr std::array<int, 8> kDu{0, 1, 1, 1, 0, -1, -1, -1};
constexpr std::array<int, 8> kDv{-1, -1, 0, 1, 1, 1, 0, -1};

}  // namespace

std::vector<MultigraphEdge> SkeletonGraph::multigraph() const {
  std::vector<MultigraphEdge> out;
  for (const auto& e : edges) out.push_back({e.a, e.b});
  return out;
}

std::vector<Eigen::Vector2i> SkeletonGraph::cycle_pixels(const std::vector<int>& cycle) const {
  require(!cycle.empty(), "cycle_pixels: empty cycle");
  std::vector<Eigen::Vector2i> out;
  // Walk the edges, each in the direction that continues from the previous one's end vertex.
  int at = -1;
  if (cycle.size() == 1) {
    at = edges.at(cycle[0]).a;
  } else {
    const Edge& e0 = edges.at(cycle[0]);
    const Edge& e1 = edges.at(cycle[1]);
    at = (e0.a == e1.a || e0.a == e1.b) ? e0.b : e0.a;  // start at e0's end not shared with e1
  }
  for (int id : cycle) {
    const Edge& e = edges.at(id);
    require(e.a == at || e.b == at, "cycle_pixels: edge ", id, " does not continue the cycle");
    out.push_back(vertices[at].pixels.front());
    if (e.a == at) {
      out.insert(out.end(), e.path.begin(), e.path.end());
      at = e.b;
    } else {
      out.insert(out.end(), e.path.rbegin(), e.path.rend());
      at = e.a;
    }
  }
  return out;
}

SkeletonGraph skeleton_graph(const BinaryImage& img) {
  const int W = img.width(), H = img.height();
  auto set = [&](int u, int v) { return u >= 0 && v >= 0 && u < W && v < H && img(u, v) != 0; };
  auto idx = [&](int u, int v) { return static_cast<std::size_t>(v) * W + u; };
  // Junction pixels: three or more runs of set pixels around the ring.
  std::vector<std::uint8_t> junction(img.size(), 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!set(u, v)) continue;
      int runs = 0;
      for (int k = 0; k < 8; ++k)
        runs += !set(u + kDu[k], v + kDv[k]) && set(u + kDu[(k + 1) % 8], v + kDv[(k + 1) % 8]);
      junction[idx(u, v)] = runs >= 3;
    }
  SkeletonGraph g;
  std::vector<int> vertex_of(img.size(), -1);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!junction[idx(u, v)] || vertex_of[idx(u, v)] >= 0) continue;
      const int id = static_cast<int>(g.vertices.size());
      g.vertices.emplace_back();
      std::vector<Eigen::Vector2i> stack{{u, v}};
      vertex_of[idx(u, v)] = id;
      while (!stack.empty()) {
        const Eigen::Vector2i p = stack.back();
        stack.pop_back();
        g.vertices[id].pixels.push_back(p);
        for (int k = 0; k < 8; ++k) {
          const int uu = p.x() + kDu[k], vv = p.y() + kDv[k];
          if (set(uu, vv) && junction[idx(uu, vv)] && vertex_of[idx(uu, vv)] < 0) {
            vertex_of[idx(uu, vv)] = id;
            stack.emplace_back(uu, vv);
          }
        }
      }
    }
  std::vector<std::uint8_t> visited(img.size(), 0);
  auto touches_vertex = [&](int u, int v, int vertex) {
    for (int k = 0; k < 8; ++k) {
      const int uu = u + kDu[k], vv = v + kDv[k];
      if (set(uu, vv) && vertex_of[idx(uu, vv)] == vertex) return true;
    }
    return false;
  };
  // Follows a branch from its first pixel; returns the vertex it reaches (or −1 for a free end).
  auto follow = [&](int start_vertex, Eigen::Vector2i p, std::vector<Eigen::Vector2i>& path) {
    path.clear();
    for (;;) {
      visited[idx(p.x(), p.y())] = 1;
      path.push_back(p);
      const int k = static_cast<int>(path.size()) - 1;
      int end = -1;
      for (int d = 0; d < 8 && end < 0; ++d) {  // another vertex next to us ends the branch
        const int uu = p.x() + kDu[d], vv = p.y() + kDv[d];
        if (set(uu, vv) && vertex_of[idx(uu, vv)] >= 0 && vertex_of[idx(uu, vv)] != start_vertex)
          end = vertex_of[idx(uu, vv)];
      }
      if (end < 0 && k >= 2 && touches_vertex(p.x(), p.y(), start_vertex)) end = start_vertex;
      if (end >= 0) return end;
      // Next branch pixel: 4-neighbours first; near the start, not another branch's first pixel.
      int next = -1;
      for (int pass = 0; pass < 2 && next < 0; ++pass)
        for (int d = pass; d < 8 && next < 0; d += 2) {
          const int uu = p.x() + kDu[d], vv = p.y() + kDv[d];
          if (!set(uu, vv) || visited[idx(uu, vv)] || vertex_of[idx(uu, vv)] >= 0) continue;
          if (k < 2 && touches_vertex(uu, vv, start_vertex)) continue;
          next = d;
        }
      if (next < 0) return -1;
      p = Eigen::Vector2i(p.x() + kDu[next], p.y() + kDv[next]);
    }
  };
  std::vector<Eigen::Vector2i> path;
  for (int id = 0; id < static_cast<int>(g.vertices.size()); ++id)
    for (std::size_t j = 0; j < g.vertices[id].pixels.size(); ++j) {
      const Eigen::Vector2i q = g.vertices[id].pixels[j];
      for (int d = 0; d < 8; ++d) {
        const int uu = q.x() + kDu[d], vv = q.y() + kDv[d];
        if (!set(uu, vv) || vertex_of[idx(uu, vv)] >= 0 || visited[idx(uu, vv)]) continue;
        const int end = follow(id, {uu, vv}, path);
        if (end >= 0) g.edges.push_back({id, end, path});
      }
    }
  // Vertices directly adjacent to each other (no branch pixel between them) are merged already;
  // what is left unvisited are junction-free components: closed loops or open curves.
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      if (!set(u, v) || visited[idx(u, v)] || vertex_of[idx(u, v)] >= 0) continue;
      const int id = static_cast<int>(g.vertices.size());
      vertex_of[idx(u, v)] = id;
      visited[idx(u, v)] = 1;
      int first = -1;
      for (int pass = 0; pass < 2 && first < 0; ++pass)
        for (int d = pass; d < 8 && first < 0; d += 2)
          if (set(u + kDu[d], v + kDv[d]) && !visited[idx(u + kDu[d], v + kDv[d])]) first = d;
      const int end = first < 0 ? -1 : follow(id, {u + kDu[first], v + kDv[first]}, path);
      if (end == id) {
        g.vertices.push_back({{{u, v}}});
        g.edges.push_back({id, id, path});
      } else {
        vertex_of[idx(u, v)] = -1;  // an open curve: no vertex; mark the rest of it visited
        std::vector<Eigen::Vector2i> stack{{u, v}};
        while (!stack.empty()) {
          const Eigen::Vector2i p = stack.back();
          stack.pop_back();
          for (int d = 0; d < 8; ++d) {
            const int uu = p.x() + kDu[d], vv = p.y() + kDv[d];
            if (set(uu, vv) && !visited[idx(uu, vv)] && vertex_of[idx(uu, vv)] < 0) {
              visited[idx(uu, vv)] = 1;
              stack.emplace_back(uu, vv);
            }
          }
        }
      }
    }
  return g;
}

}  // namespace hemline::topology
