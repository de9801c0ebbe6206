#include "hemline/sim/constraint_order.hpp"

#include <set>

#include "hemline/core/error.hpp"

namespace hemline::sim {

std::vector<int> overlapped_order(int n_particles, const std::vector<ConstraintParticles>& parts,
                                  int window) {
  require(window >= 0, "overlapped_order: window = ", window, " must be >= 0");
  require(n_particles >= 0, "overlapped_order: n_particles = ", n_particles, " must be >= 0");
  const int count = static_cast<int>(parts.size());
  // Per particle, the constraints touching it in index order (CSR).
  std::vector<int> start(n_particles + 1, 0);
  for (int k = 0; k < count; ++k)
    for (const int p : parts[k]) {
      require(p >= -1 && p < n_particles, "overlapped_order: constraint ", k, " touches particle ",
              p, ", outside [-1, ", n_particles, ")");
      if (p >= 0) ++start[p + 1];
    }
  for (int p = 0; p < n_particles; ++p) start[p + 1] += start[p];
  std::vector<int> list(start.back()), fill(start.begin(), start.end() - 1);
  for (int k = 0; k < count; ++k)
    for (const int p : parts[k])
      if (p >= 0) list[fill[p]++] = k;
  // Constraint k is ready when it is the first constraint not yet placed of each of its particles.
  std::vector<int> next(start.begin(), start.end() - 1);
  auto ready = [&](int k) {
    for (const int p : parts[k])
      if (p >= 0 && list[next[p]] != k) return false;
    return true;
  };
  std::set<int> candidates;
  for (int k = 0; k < count; ++k)
    if (ready(k)) candidates.insert(k);
  std::vector<int> last(n_particles, -window - 1);  // position of each particle's last use
  std::vector<int> order;
  order.reserve(count);
  constexpr int kScan = 32;  // ready constraints looked at, lowest index first (measured: 128 same)
  while (!candidates.empty()) {
    const int pos = static_cast<int>(order.size());
    auto pick = candidates.begin();
    int scanned = 0;
    for (auto it = candidates.begin(); it != candidates.end() && scanned < kScan; ++it, ++scanned) {
      bool apart = true;
      for (const int p : parts[*it]) apart = apart && (p < 0 || last[p] < pos - window);
      if (apart) {
        pick = it;
        break;
      }
    }
    const int k = *pick;
    candidates.erase(pick);
    order.push_back(k);
    for (const int p : parts[k])
      if (p >= 0) last[p] = pos, ++next[p];
    // Then the particles' next constraints (all of k's particles advanced first: one named twice
    // must not find k ready again).
    for (const int p : parts[k])
      if (p >= 0 && next[p] < start[p + 1] && ready(list[next[p]]))
        candidates.insert(list[next[p]]);
  }
  // Every constraint is placed: the lowest-index one not yet placed is always ready (the earlier
  // constraints on its particles have lower indices).
  return order;
}

}  // namespace hemline::sim
