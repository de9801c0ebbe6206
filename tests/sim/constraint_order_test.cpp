#include "hemline/sim/constraint_order.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "hemline/core/error.hpp"
#include "hemline/sim/garment.hpp"
#include "hemline/sim/mesh_topology.hpp"

namespace hemline::sim {
namespace {

struct Constraints {
  int particles = 0;
  std::vector<ConstraintParticles> parts;
};

// The knit cap's edges (mesh order) and its hinges (the four particles of two triangles).
Constraints cap_edges() {
  const TriangleMesh m = make_garment(GarmentKind::KnitCap, {}).mesh;
  Constraints c{static_cast<int>(m.vertices.size()), {}};
  for (const auto& e : mesh_edges(m)) c.parts.push_back({e.a, e.b, -1, -1});
  return c;
}

Constraints cap_hinges() {
  const TriangleMesh m = make_garment(GarmentKind::KnitCap, {}).mesh;
  Constraints c{static_cast<int>(m.vertices.size()), {}};
  for (const auto& e : mesh_edges(m)) {
    if (e.triangles[1] < 0) continue;
    ConstraintParticles p{e.a, e.b, -1, -1};
    int k = 2;
    for (const int t : e.triangles)
      for (const int v : m.triangles[t])
        if (v != e.a && v != e.b) p[k++] = v;
    c.parts.push_back(p);
  }
  return c;
}

// Gauss–Seidel over the constraints in `order`: each pulls its particles towards their mean by a
// step that depends nonlinearly (square root, division) on their positions.
std::vector<double> project(const Constraints& c, const std::vector<int>& order) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> x(3 * c.particles);
  for (double& v : x) v = u(rng);
  for (int sweep = 0; sweep < 3; ++sweep)
    for (const int k : order) {
      double mean[3] = {0, 0, 0};
      int n = 0;
      for (const int p : c.parts[k])
        if (p >= 0) {
          for (int a = 0; a < 3; ++a) mean[a] += x[3 * p + a];
          ++n;
        }
      for (const int p : c.parts[k])
        if (p >= 0) {
          double d2 = 0;
          for (int a = 0; a < 3; ++a) d2 += std::pow(x[3 * p + a] - mean[a] / n, 2);
          const double s = 0.3 / (1 + std::sqrt(d2));
          for (int a = 0; a < 3; ++a) x[3 * p + a] += s * (mean[a] / n - x[3 * p + a]);
        }
    }
  return x;
}

std::vector<int> index_order(std::size_t n) {
  std::vector<int> o(n);
  for (std::size_t k = 0; k < n; ++k) o[k] = static_cast<int>(k);
  return o;
}

// Fraction of constraints that share a particle with one of the `window` before them.
double waiting_fraction(const Constraints& c, const std::vector<int>& order, int window) {
  int waits = 0;
  for (std::size_t k = 0; k < order.size(); ++k) {
    bool shares = false;
    for (std::size_t j = k >= static_cast<std::size_t>(window) ? k - window : 0; j < k; ++j)
      for (const int p : c.parts[order[k]])
        for (const int q : c.parts[order[j]]) shares = shares || (p >= 0 && p == q);
    waits += shares;
  }
  return static_cast<double>(waits) / static_cast<double>(order.size());
}

TEST(ConstraintOrder, GivesTheSameGaussSeidelResultBitForBitAndOverlaps) {
  for (const Constraints& c : {cap_edges(), cap_hinges()}) {
    const auto mesh_order = index_order(c.parts.size());
    const auto order = overlapped_order(c.particles, c.parts, 4);
    // A permutation ...
    auto sorted = order;
    std::sort(sorted.begin(), sorted.end());
    ASSERT_EQ(sorted, mesh_order);
    // ... that keeps, per particle, the constraints' sequence ...
    std::vector<int> last(c.particles, -1);
    for (const int k : order)
      for (const int p : c.parts[k])
        if (p >= 0) {
          ASSERT_LT(last[p], k) << "particle " << p;
          last[p] = k;
        }
    // ... so the projections are equal (EXPECT_EQ on doubles: bit for bit) ...
    EXPECT_EQ(project(c, order), project(c, mesh_order));
    // ... and consecutive constraints are mostly apart (mesh order: mostly not).
    const double before = waiting_fraction(c, mesh_order, 4);
    const double after = waiting_fraction(c, order, 4);
    EXPECT_GT(before, 0.6);
    EXPECT_LT(after, 0.1) << "mesh order " << before;
  }
}

TEST(ConstraintOrder, ARepeatedParticleAndEmptyInputWork) {
  // A constraint that names a particle twice, and one with no particle at all.
  const std::vector<ConstraintParticles> parts{{0, 0, 1, -1}, {-1, -1, -1, -1}, {1, 2, -1, -1}};
  EXPECT_EQ(overlapped_order(3, parts, 2).size(), 3u);
  EXPECT_TRUE(overlapped_order(0, {}, 4).empty());
}

TEST(ConstraintOrder, BadInputIsNamed) {
  EXPECT_THROW(overlapped_order(2, {{0, 1, -1, -1}}, -1), InvalidArgument);
  try {
    overlapped_order(2, {{0, 1, -1, -1}, {1, 2, -1, -1}}, 4);
    FAIL();
  } catch (const InvalidArgument& e) {
    EXPECT_NE(std::string(e.what()).find("constraint 1 touches particle 2"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(overlapped_order(2, {{0, -2, -1, -1}}, 4), InvalidArgument);
}

}  // namespace
}  // namespace hemline::sim
