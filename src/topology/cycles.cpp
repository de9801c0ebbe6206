#include "hemline/topology/cycles.hpp"

#include <algorithm>
#include <functional>
#include <set>

#include "hemline/core/error.hpp"

namespace hemline::topology {
namespace {

// A path-edge: its vertex sequence (front, …, back) and the original edges along it.
struct PathEdge {
  std::vector<int> vertices;
  std::vector<int> edges;
  bool alive = true;
  int other(int v) const { return vertices.front() == v ? vertices.back() : vertices.front(); }
};

// p oriented so that it ends at v (vertices and edges reversed if it starts there).
void oriented_to(const PathEdge& p, int v, std::vector<int>& vs, std::vector<int>& es) {
  vs = p.vertices;
  es = p.edges;
  if (vs.back() != v) {
    std::reverse(vs.begin(), vs.end());
    std::reverse(es.begin(), es.end());
  }
}

}  // namespace

CycleSearch simple_cycles(int n, const std::vector<MultigraphEdge>& edges,
                          const CycleLimits& limits) {
  require(n >= 0, "simple_cycles: vertex count ", n, " must be >= 0");
  for (std::size_t i = 0; i < edges.size(); ++i)
    require(edges[i].a >= 0 && edges[i].a < n && edges[i].b >= 0 && edges[i].b < n,
            "simple_cycles: edge ", i, " (", edges[i].a, ", ", edges[i].b,
            ") names a vertex outside [0, ", n, ")");
  CycleSearch out;
  std::vector<PathEdge> paths;
  std::vector<std::vector<int>> incident(n);  // path ids per vertex (may hold dead ones)
  for (std::size_t i = 0; i < edges.size(); ++i) {
    const int e = static_cast<int>(i);
    if (edges[i].a == edges[i].b) {
      out.cycles.push_back({e});
      continue;
    }
    paths.push_back({{edges[i].a, edges[i].b}, {e}});
    incident[edges[i].a].push_back(static_cast<int>(paths.size()) - 1);
    incident[edges[i].b].push_back(static_cast<int>(paths.size()) - 1);
  }
  std::vector<std::uint8_t> removed(n, 0);
  std::vector<int> mark(n, -1);  // vertex → stamp, for the disjointness test
  int stamp = 0;
  // Removal order: fewest distinct neighbours first, then least degree. Any order finds every
  // cycle; Hanser's least degree alone lets parallel path-edges pile up on a frontier (a ladder's
  // two ends) and then jumps into the graph's interior, where the path graph explodes.
  std::vector<int> seen(n, -1);
  auto cost = [&](int v) {
    long distinct = 0, degree = 0;
    for (int p : incident[v]) {
      if (!paths[p].alive) continue;
      ++degree;
      const int w = paths[p].other(v);
      if (seen[w] != v) seen[w] = v, ++distinct;
    }
    return distinct * 1000000 + degree;
  };
  for (int step = 0; step < n; ++step) {
    int v = -1;
    long best = 0;
    for (int u = 0; u < n; ++u) {
      if (removed[u]) continue;
      const long c = cost(u);
      if (v < 0 || c < best) v = u, best = c;
    }
    std::vector<int> here;
    for (int p : incident[v])
      if (paths[p].alive) here.push_back(p);
    std::vector<int> v1, e1, v2, e2;
    for (std::size_t i = 0; i < here.size(); ++i) {
      for (std::size_t j = i + 1; j < here.size(); ++j) {
        const PathEdge& p = paths[here[i]];
        const PathEdge& q = paths[here[j]];
        // Disjoint except at v (and at their far ends, which closes a cycle).
        ++stamp;
        for (int x : p.vertices) mark[x] = stamp;
        const int x = p.other(v), y = q.other(v);
        bool disjoint = true;
        for (int w : q.vertices)
          if (w != v && !(w == y && y == x) && mark[w] == stamp) disjoint = false;
        if (!disjoint) continue;
        oriented_to(p, v, v1, e1);  // x … v
        oriented_to(q, v, v2, e2);  // y … v
        if (x == y) {
          std::vector<int> c = e1;
          c.insert(c.end(), e2.rbegin(), e2.rend());
          out.cycles.push_back(std::move(c));
          if (out.cycles.size() >= limits.max_cycles) {
            out.complete = false;
            return out;
          }
          continue;
        }
        PathEdge r;
        r.vertices = v1;
        r.vertices.insert(r.vertices.end(), v2.rbegin() + 1, v2.rend());
        r.edges = e1;
        r.edges.insert(r.edges.end(), e2.rbegin(), e2.rend());
        paths.push_back(std::move(r));
        const int id = static_cast<int>(paths.size()) - 1;
        incident[x].push_back(id);
        incident[y].push_back(id);
        if (paths.size() > limits.max_paths) {
          out.complete = false;
          return out;
        }
      }
    }
    for (int p : here) paths[p].alive = false;
    removed[v] = 1;
    std::size_t alive = 0;
    for (const auto& p : paths) alive += p.alive;
    out.largest_path_graph = std::max(out.largest_path_graph, alive);
    // Compact dead paths now and then so that memory follows the live graph.
    if (paths.size() > 4 * alive + 1024) {
      std::vector<int> remap(paths.size(), -1);
      std::vector<PathEdge> kept;
      for (std::size_t k = 0; k < paths.size(); ++k)
        if (paths[k].alive)
          remap[k] = static_cast<int>(kept.size()), kept.push_back(std::move(paths[k]));
      paths = std::move(kept);
      for (auto& inc : incident) {
        std::vector<int> next;
        for (int p : inc)
          if (remap[p] >= 0) next.push_back(remap[p]);
        inc = std::move(next);
      }
    }
  }
  return out;
}

std::vector<std::vector<int>> simple_cycles_brute_force(int n,
                                                        const std::vector<MultigraphEdge>& edges) {
  std::vector<std::vector<std::pair<int, int>>> adj(n);  // (neighbour, edge)
  for (std::size_t i = 0; i < edges.size(); ++i) {
    adj[edges[i].a].emplace_back(edges[i].b, static_cast<int>(i));
    if (edges[i].a != edges[i].b) adj[edges[i].b].emplace_back(edges[i].a, static_cast<int>(i));
  }
  std::set<std::vector<int>> found;
  std::vector<std::uint8_t> on(n, 0);
  std::vector<int> path;
  std::function<void(int, int)> dfs = [&](int s, int u) {
    for (const auto& [w, e] : adj[u]) {
      if (!path.empty() && e == path.back()) continue;  // not back along the same edge
      if (std::find(path.begin(), path.end(), e) != path.end()) continue;
      if (w == s) {
        std::vector<int> c = path;
        c.push_back(e);
        std::sort(c.begin(), c.end());
        found.insert(c);
      } else if (w > s && !on[w]) {
        on[w] = 1;
        path.push_back(e);
        dfs(s, w);
        path.pop_back();
        on[w] = 0;
      }
    }
  };
  for (int s = 0; s < n; ++s) {
    on[s] = 1;
    dfs(s, s);
    on[s] = 0;
  }
  return {found.begin(), found.end()};
}

}  // namespace hemline::topology
