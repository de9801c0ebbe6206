// (Active-)CMA-ES with ask/tell (thesis 6.1.2; Hansen, "The CMA Evolution Strategy: A Tutorial",
// arXiv:1604.00772, and Jastrebski & Arnold 2006 for the active update).
//
// Defaults are the tutorial's current ones: λ = 4 + ⌊3 ln n⌋, μ = ⌊λ/2⌋, log weights with negative
// weights for the λ − μ worst (active update, scaled by min(α_μ⁻, α_μeff⁻, α_posdef⁻)), c_1, c_μ,
// c_σ, d_σ, c_c, h_σ stalling of the rank-one path, and the Mahalanobis rescaling of negative
// contributions (w°). The covariance is symmetrised and eigendecomposed every generation when
// n ≤ 40 (lazily, every ⌈1/(10 n (c_1 + c_μ))⌉ generations, above); eigenvalues are floored at
// max eigenvalue × 1e-20 (reported as a condition stop long before).
//
// Box bounds are handled by a smooth transform (C¹ piecewise quadratic/identity, periodic
// reflection outside): the search distribution lives in an unbounded genotype space, every asked
// phenotype lies inside [lower, upper]; tell() takes the values of the asked phenotypes.
//
// Non-finite objective values are ranked after every finite value and take no part in the update
// (weight 0): they neither pull the mean nor shrink the covariance. A generation whose values are
// all non-finite changes nothing and stops the run with StopReason::NonFiniteGeneration.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <limits>
#include <optional>
#include <random>
#include <span>
#include <string_view>
#include <vector>

namespace hemline::policy {

using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;

/// Why a run stopped (None while it is running).
enum class StopReason {
  None,
  TargetReached,   ///< best value ≤ options.target
  MaxEvaluations,  ///< evaluations ≥ options.max_evaluations
  MaxGenerations,  ///< generations ≥ options.max_generations
  TolFun,          ///< range of recent best values and of this generation < tol_fun
  TolX,            ///< σ · max(√diag C, |p_c|) < tol_x · σ₀
  TolUpSigma,      ///< σ · √max eig(C) > tol_up_sigma · σ₀ (diverging)
  Stagnation,      ///< median of the newest 20 % of best/median values not better than the oldest
  ConditionCov,    ///< cond(C) > max_condition (1e14)
  NoEffectAxis,    ///< adding 0.1 σ √λᵢ bᵢ to the mean changes nothing
  NoEffectCoord,   ///< adding 0.2 σ √Cᵢᵢ to a coordinate changes nothing
  NonFiniteGeneration,  ///< every value of a generation was NaN or ±inf
};
std::string_view to_string(StopReason r);
/// The inverse of to_string. @throws InvalidArgument for another name.
StopReason parse_stop_reason(std::string_view name);

/// Box bounds, lower[i] < upper[i], both finite.
struct Bounds {
  Vector lower, upper;
};

/// How tell() treats a candidate set narrowed by keep(…, biased = true) (surrogate pre-selection).
enum class PreselectionCorrection {
  /// Tell as if the set were an i.i.d. sample (biases the step-size path: σ can diverge).
  None,
  /// As for injected solutions (Hansen 2011, "Injecting external solutions into CMA-ES"): every
  /// kept
  /// step, and √μ_eff times the mean step in both paths, clipped to Mahalanobis length
  /// √n + 2n/(n + 2).
  MahalanobisClip,
};

struct CmaesOptions {
  int population = 0;  ///< λ; 0 = 4 + ⌊3 ln n⌋
  int parents = 0;     ///< μ; 0 = ⌊λ/2⌋
  bool active = true;  ///< negative weights for the λ − μ worst (Active-CMA-ES)
  std::uint64_t seed = 1;
  long max_evaluations = 0;  ///< told values (real or surrogate); 0 = unlimited
  long max_generations = 0;  ///< 0 = unlimited
  double target = -std::numeric_limits<double>::infinity();
  double tol_fun = 1e-11;
  double tol_x = 1e-11;  ///< relative to σ₀
  double tol_up_sigma = 1e20;
  double max_condition = 1e14;
  /// 0 = every generation for n ≤ 40, lazily above; otherwise every `eigen_interval` generations.
  int eigen_interval = 0;
  std::optional<Bounds> bounds;
  PreselectionCorrection correction = PreselectionCorrection::MahalanobisClip;
};

/// The strategy parameters derived from n and the options (exposed for tests and docs).
struct CmaesParameters {
  int n = 0, lambda = 0, mu = 0;
  std::vector<double> weights;  ///< λ weights, positive ones sum to 1, negative ones to −α
  double mu_eff = 0, mu_eff_neg = 0;
  double c_sigma = 0, d_sigma = 0, c_c = 0, c_1 = 0, c_mu = 0, chi_n = 0;
};
/// @throws InvalidArgument if n < 1, λ < 2 or μ not in [1, λ].
CmaesParameters cmaes_parameters(int n, int lambda, int mu, bool active);

class Cmaes {
 public:
  /// @throws InvalidArgument if x0 is empty or not finite, σ₀ ≤ 0 or not finite, the options are
  /// out
  ///   of range, or bounds have the wrong size, lower ≥ upper, or x0 outside them.
  Cmaes(const Vector& x0, double sigma0, const CmaesOptions& options = {});

  /// Draws `count` candidates (0 = λ) from N(m, σ² C); returns their phenotypes (inside the
  /// bounds). The set stays current until tell().
  const std::vector<Vector>& ask(int count = 0);
  /// Draws `slots` × `per_slot` candidates for length-preserving pre-selection: slot j has one
  /// Mahalanobis length r_j ~ χ_n, and its `per_slot` candidates (indices j·per_slot + i) are
  /// r_j times independent uniform directions. Keeping one candidate per slot yields a set whose
  /// step lengths are exactly those of an i.i.d. sample, whatever chose the directions.
  /// @throws InvalidArgument if slots < 1 or per_slot < 1.
  const std::vector<Vector>& ask_slots(int slots, int per_slot);
  /// Narrows the current set to `indices` (increasing order not required, no repeats). `biased`
  /// marks it as not an i.i.d. sample (chosen by a surrogate): tell() then applies
  /// options.correction.
  /// @throws InvalidArgument on an empty list, out-of-range or repeated index, or no current set.
  void keep(std::span<const int> indices, bool biased);
  /// Updates the distribution with the objective values of the current set, in order.
  /// @throws InvalidArgument if there is no current set or the sizes differ.
  void tell(std::span<const double> values);

  /// Stop reason after the last tell (None: go on).
  StopReason stop() const { return stop_; }

  int dimension() const { return params_.n; }
  const CmaesParameters& parameters() const { return params_; }
  /// Mean as phenotype (inside the bounds) — the current optimal policy.
  Vector mean() const;
  const Vector& mean_genotype() const { return mean_; }
  double sigma() const { return sigma_; }
  const Matrix& covariance() const { return C_; }
  /// C^{-1/2} as of the last eigendecomposition.
  const Matrix& inverse_sqrt_covariance() const { return invsqrtC_; }
  const Vector& sigma_path() const { return p_sigma_; }
  long evaluations() const { return evaluations_; }
  long generations() const { return generations_; }
  /// Best value and phenotype told so far (value +inf before the first finite one).
  double best_value() const { return best_value_; }
  const Vector& best_x() const { return best_x_; }
  /// Phenotypes of the current set (after ask / keep, until tell).
  const std::vector<Vector>& current_set() const { return phenotypes_; }
  /// Genotypes of the current set (for surrogates that work in genotype space).
  const std::vector<Vector>& current_genotypes() const { return genotypes_; }
  /// Genotype → phenotype (identity without bounds).
  Vector to_phenotype(const Vector& genotype) const;
  /// Mahalanobis norm ‖C^{-1/2} (x − m)‖ / σ of a genotype.
  double mahalanobis(const Vector& genotype) const;

 private:
  void update_eigen();
  void check_stop(std::span<const double> sorted_values);
  const std::vector<double>& weights_for(int count);

  CmaesOptions opt_;
  CmaesParameters params_;
  double sigma0_;
  Vector mean_, p_sigma_, p_c_;
  Matrix C_, B_, invsqrtC_;
  Vector D_;  ///< √eigenvalues
  double sigma_;
  long evaluations_ = 0, generations_ = 0, eigen_generation_ = -1;
  int eigen_interval_ = 1;
  std::mt19937_64 rng_;
  std::normal_distribution<double> normal_;
  std::vector<Vector> genotypes_, phenotypes_;
  bool biased_ = false;
  StopReason stop_ = StopReason::None;
  double best_value_ = std::numeric_limits<double>::infinity();
  Vector best_x_;
  std::vector<double> best_history_, median_history_;
  int weights_count_ = -1;
  CmaesParameters weights_cache_;
};

/// Result of minimize().
struct MinimizeResult {
  Vector x;  ///< best phenotype found
  double value = std::numeric_limits<double>::infinity();
  long evaluations = 0;
  int restarts = 0;
  StopReason reason = StopReason::None;
};

struct MinimizeOptions {
  CmaesOptions cmaes;
  /// IPOP restarts (λ doubled each time, from x0) after a stop other than target / budget.
  int restarts = 0;
};

/// Minimises `f` from x0 with step size σ₀; max_evaluations and target count over all restarts.
/// @throws InvalidArgument as Cmaes().
MinimizeResult minimize(const std::function<double(const Vector&)>& f, const Vector& x0,
                        double sigma0, const MinimizeOptions& options = {});

}  // namespace hemline::policy
