#include "hemline/policy/surrogate.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "test_util.hpp"

namespace hemline::policy {
namespace {

TEST(KnnSurrogate, PredictsTheMeanOfTheKNearest) {
  KnnSurrogate m(2);
  for (int i = 0; i < 10; ++i) m.add(Vector::Constant(1, i), 10.0 * i);
  EXPECT_DOUBLE_EQ(m.predict(Vector::Constant(1, 3.2)), (30 + 40) / 2.0);
  EXPECT_DOUBLE_EQ(m.predict(Vector::Constant(1, -5)), (0 + 10) / 2.0);
  m.add(Vector::Constant(1, 100), std::nan(""));  // non-finite values stay out
  EXPECT_EQ(m.size(), 10u);
  KnnSurrogate one(1, 3);  // archive keeps the newest 3
  for (int i = 0; i < 5; ++i) one.add(Vector::Constant(1, i), i);
  EXPECT_EQ(one.size(), 3u);
  EXPECT_DOUBLE_EQ(one.predict(Vector::Constant(1, 0)), 2.0);
}

TEST(KnnSurrogate, BruteForceOracleInFiveDimensions) {
  std::mt19937_64 rng(4);
  std::normal_distribution<double> g;
  KnnSurrogate m(3);
  std::vector<Vector> pts;
  std::vector<double> vals;
  for (int i = 0; i < 200; ++i) {
    Vector x(5);
    for (auto& v : x) v = g(rng);
    pts.push_back(x);
    vals.push_back(g(rng));
    m.add(x, vals.back());
  }
  Matrix M = Matrix::Random(5, 5) + 3 * Matrix::Identity(5, 5);
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) m.set_metric(M);
    for (int q = 0; q < 20; ++q) {
      Vector x(5);
      for (auto& v : x) v = g(rng);
      std::vector<std::pair<double, int>> d;
      for (int i = 0; i < 200; ++i)
        d.emplace_back(pass ? (M * (pts[i] - x)).squaredNorm() : (pts[i] - x).squaredNorm(), i);
      std::sort(d.begin(), d.end());
      EXPECT_NEAR(m.predict(x), (vals[d[0].second] + vals[d[1].second] + vals[d[2].second]) / 3,
                  1e-12);
    }
  }
}

TEST(KendallTau, KnownAnswers) {
  const std::vector<double> a{1, 2, 3, 4}, b{10, 20, 30, 40}, c{4, 3, 2, 1}, d{1, 3, 2, 4};
  EXPECT_DOUBLE_EQ(kendall_tau(a, b), 1.0);
  EXPECT_DOUBLE_EQ(kendall_tau(a, c), -1.0);
  EXPECT_DOUBLE_EQ(kendall_tau(a, d), 4.0 / 6.0);
}

// The measured failure of naive pre-selection (issue 8): a Euclidean k-NN prefers short steps
// along the small axes of C, so the covariance collapses on a rotated, ill-conditioned ellipsoid.
// The Mahalanobis metric removes the bias; both schemes run here on the same problem.
double rotated_ellipsoid_2d(const Vector& x) {
  const double a = 0.6, c = std::cos(a), s = std::sin(a);
  const double z0 = c * (x[0] - 1) - s * (x[1] - 1), z1 = s * (x[0] - 1) + c * (x[1] - 1);
  return z0 * z0 + 1e6 * z1 * z1;
}

// Runs es to its stop on f; returns the stop reason.
template <class F>
StopReason run_to_stop(SurrogateCmaes& es, F&& f) {
  while (es.stop() == StopReason::None) {
    const auto& xs = es.ask();
    std::vector<double> v;
    for (const auto& x : xs) v.push_back(f(x));
    es.tell(v);
  }
  return es.stop();
}

int solved(SurrogateMetric metric, PreselectionMode mode) {
  int ok = 0;
  for (int seed = 1; seed <= 8; ++seed) {
    CmaesOptions co;
    co.seed = seed;
    co.target = 1e-8;
    co.max_evaluations = 6000;
    SurrogateOptions so;
    so.preselect = 60;
    so.k = 5;
    so.metric = metric;
    so.mode = mode;
    so.min_rank_correlation = -1;  // the model in every generation, choosing the whole
    so.preselect_share = 1;        // population: the metric alone decides
    SurrogateCmaes es(Vector::Constant(2, 3.0), 2.0, co, so);
    ok += run_to_stop(es, rotated_ellipsoid_2d) == StopReason::TargetReached;
  }
  return ok;
}

TEST(SurrogateCmaes, MahalanobisMetricFixesThePreselectionCollapse) {
  EXPECT_LE(solved(SurrogateMetric::Euclidean, PreselectionMode::Rank), 2);
  EXPECT_EQ(solved(SurrogateMetric::Mahalanobis, PreselectionMode::Rank), 8);
}

TEST(SurrogateCmaes, PreselectionSavesEvaluationsOnTheSphere) {
  auto run = [](int preselect) {
    long evals = 0;
    for (int seed = 1; seed <= 5; ++seed) {
      CmaesOptions co;
      co.seed = seed;
      co.target = 1e-8;
      co.max_evaluations = 20000;
      SurrogateOptions so;
      so.preselect = preselect;
      so.k = 5;
      SurrogateCmaes es(Vector::Constant(6, 2.0), 2.0, co, so);
      EXPECT_EQ(run_to_stop(es, [](const Vector& x) { return x.squaredNorm(); }),
                StopReason::TargetReached);
      evals += es.evaluations();
    }
    return evals;
  };
  EXPECT_LT(1.2 * run(60), run(0));
}

TEST(SurrogateCmaes, ReplacementEvaluatesOnlyPartOfTheGeneration) {
  CmaesOptions co;
  co.population = 9;
  SurrogateOptions so;
  so.replace_share = 1.0 / 3;
  SurrogateCmaes es(Vector::Zero(3), 1.0, co, so);
  // First generation: no model yet, all 9 real; then 6 real + 3 from the model.
  EXPECT_EQ(es.ask().size(), 9u);
  es.tell(std::vector<double>(9, 1.0));
  EXPECT_EQ(es.ask().size(), 6u);
  es.tell(std::vector<double>(6, 1.0));
  EXPECT_EQ(es.evaluations(), 15);
  EXPECT_EQ(es.cmaes().evaluations(), 18);
}

TEST(SurrogateCmaes, BadInputIsNamed) {
  SurrogateOptions so;
  so.preselect = 5;
  EXPECT_INVALID(SurrogateCmaes(Vector::Zero(3), 1.0, {}, so), "larger than the population");
  so = {};
  so.replace_share = 1;
  EXPECT_INVALID(SurrogateCmaes(Vector::Zero(3), 1.0, {}, so), "replace_share");
  so = {};
  so.k = 0;
  EXPECT_INVALID(SurrogateCmaes(Vector::Zero(3), 1.0, {}, so), "k = 0");
  KnnSurrogate m(2);
  EXPECT_INVALID(m.predict(Vector::Zero(2)), "archive is empty");
  m.add(Vector::Zero(2), 1);
  EXPECT_INVALID(m.predict(Vector::Zero(3)), "entries");
  EXPECT_INVALID(m.add(Vector::Constant(2, std::nan("")), 1), "non-finite");
}

}  // namespace
}  // namespace hemline::policy
