// The thesis's surrogate-enhanced Active-CMA-ES (6.1.2): a k-nearest-neighbour regression of the
// archive of real evaluations, used (i) for pre-selection — draw λ_pre > λ candidates, evaluate
// for real only the λ best under the model — and (ii) to replace a share of the real evaluations
// of a generation by model values.
//
// Pre-selection chooses a set that is not an i.i.d. sample of the search distribution; telling it
// as if it were fails on ill-conditioned problems (measured: 0/15 runs solve a 2-D rotated
// ellipsoid). The cause is the Euclidean k-NN distance: the nearest archive points lie along the
// short axes of C, so the model prefers steps along them, the rank-μ update shrinks C there, and C
// collapses. Measuring distances in the search distribution's coordinates (Mahalanobis, C^{-1/2}/σ)
// removes that bias (15/15). Further, measured on sphere / rotated ellipsoid / Rosenbrock in
// 2–10-D: the model chooses only half of the population (the other half are plain i.i.d. draws,
// which keeps the exploration pre-selection would otherwise starve — fewer runs end in Rosenbrock's
// local minimum), the kept steps are told with Mahalanobis-length clipping
// (PreselectionCorrection::MahalanobisClip), and the model sits out a generation after it ranked
// the previous one poorly (Kendall τ < 0.3). `bench/cmaes_bench.sh` measures the result.
#pragma once

#include <cstddef>
#include <functional>
#include <limits>
#include <random>
#include <vector>

#include "hemline/policy/cmaes.hpp"

namespace hemline::policy {

/// k-NN regression: the prediction is the mean value of the k nearest archive points (ties broken
/// by insertion order). The distance is ‖M (a − x)‖ for a metric M (identity: Euclidean) — with
/// M = C^{-1/2}/σ the model sees the archive in the search distribution's own coordinates, so that
/// it is invariant, like CMA-ES, to linear transformations of the search space. Non-finite values
/// are not added to the archive.
class KnnSurrogate {
 public:
  /// @throws InvalidArgument if k < 1.
  /// `max_archive` > 0 keeps only the newest points.
  explicit KnnSurrogate(int k, std::size_t max_archive = 0);
  /// @throws InvalidArgument if x has the wrong dimension or is not finite.
  void add(const Vector& x, double value);
  /// @throws InvalidArgument if the archive is empty or x has the wrong dimension.
  double predict(const Vector& x) const;
  /// Sets the metric M (n × n); identity until called.
  /// @throws InvalidArgument if M is not n × n for the archive's n or not finite.
  void set_metric(const Matrix& M);
  std::size_t size() const { return values_.size(); }
  int k() const { return k_; }

 private:
  int k_;
  std::size_t max_archive_;
  std::vector<Vector> points_, mapped_;  ///< archive points, and M times them
  std::vector<double> values_;
  Matrix metric_;  ///< empty = identity
};

/// How λ of the λ_pre candidates are pre-selected.
enum class PreselectionMode {
  /// The λ best of λ_pre i.i.d. candidates under the model (the thesis's wording).
  Rank,
  /// λ slots of ⌈λ_pre/λ⌉ candidates that share one χ_n step length; the model picks the best
  /// direction per slot. The model can then only bias directions, never step lengths — a k-NN model
  /// prefers short steps towards known good points, which under Rank shrinks C to collapse.
  LengthPreserving,
};

/// The k-NN distance: Euclidean in the search space (the thesis), or Mahalanobis under the current
/// search distribution (M = C^{-1/2}/σ, refreshed every generation).
enum class SurrogateMetric { Euclidean, Mahalanobis };

struct SurrogateOptions {
  PreselectionMode mode = PreselectionMode::Rank;
  SurrogateMetric metric = SurrogateMetric::Mahalanobis;
  /// λ_pre: candidates drawn per generation before pre-selection; 0 = no pre-selection.
  /// Must be 0 or > λ.
  int preselect = 0;
  /// Share of the λ candidates chosen by the model; the others are the first i.i.d. draws, kept
  /// unconditionally (exploration the model cannot veto). In (0, 1].
  double preselect_share = 0.5;
  /// Share of each generation's λ candidates whose value comes from the model instead of a real
  /// evaluation, in [0, 1). The replaced candidates are chosen at random.
  double replace_share = 0;
  int k = 2;  ///< neighbours of the k-NN regression
  /// The model is used in a generation only if its predictions for the previous generation's real
  /// evaluations had Kendall rank correlation ≥ this with the true values (−1 = always use it).
  double min_rank_correlation = 0.3;
  std::size_t max_archive = 0;  ///< 0 = keep every real evaluation
};

/// Active-CMA-ES with k-NN pre-selection and replacement; the model is used once it holds at least
/// λ points. ask() returns the candidates to evaluate for real; tell() takes their values.
class SurrogateCmaes {
 public:
  /// @throws InvalidArgument as Cmaes, or if preselect is not 0 and ≤ λ, replace_share is outside
  ///   [0, 1) or k < 1.
  SurrogateCmaes(const Vector& x0, double sigma0, const CmaesOptions& cmaes = {},
                 const SurrogateOptions& surrogate = {});

  /// The candidates of this generation that need a real evaluation (phenotypes).
  const std::vector<Vector>& ask();
  /// Their values, in order (non-finite ones are handled as by Cmaes and kept out of the model).
  void tell(std::span<const double> values);

  const Cmaes& cmaes() const { return es_; }
  StopReason stop() const { return es_.stop(); }
  Vector mean() const { return es_.mean(); }
  /// Real evaluations so far.
  long evaluations() const { return real_evaluations_; }
  const KnnSurrogate& model() const { return model_; }
  /// Kendall τ of the model on the last generation's real evaluations (NaN before the model
  /// exists).
  double last_rank_correlation() const { return tau_; }

 private:
  Cmaes es_;
  SurrogateOptions opt_;
  KnnSurrogate model_;
  std::mt19937_64 rng_;
  std::vector<Vector> real_;
  std::vector<int> real_index_;  ///< index of each real candidate in the told set
  std::vector<double> set_values_;
  long real_evaluations_ = 0;
  double tau_ = std::numeric_limits<double>::quiet_NaN();
};

/// Kendall's τ_a of two equally long sequences (ties count 0); 0 for fewer than two items.
double kendall_tau(std::span<const double> a, std::span<const double> b);

}  // namespace hemline::policy
