#include "hemline/policy/cmaes.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <numeric>

#include "hemline/core/error.hpp"

namespace hemline::policy {

std::string_view to_string(StopReason r) {
  switch (r) {
    case StopReason::None:
      return "none";
    case StopReason::TargetReached:
      return "target";
    case StopReason::MaxEvaluations:
      return "max-evaluations";
    case StopReason::MaxGenerations:
      return "max-generations";
    case StopReason::TolFun:
      return "tolfun";
    case StopReason::TolX:
      return "tolx";
    case StopReason::TolUpSigma:
      return "tolupsigma";
    case StopReason::Stagnation:
      return "stagnation";
    case StopReason::ConditionCov:
      return "condition";
    case StopReason::NoEffectAxis:
      return "noeffectaxis";
    case StopReason::NoEffectCoord:
      return "noeffectcoord";
    case StopReason::NonFiniteGeneration:
      return "nonfinite-generation";
  }
  return "?";
}

StopReason parse_stop_reason(std::string_view name) {
  for (int r = 0; r <= static_cast<int>(StopReason::NonFiniteGeneration); ++r)
    if (to_string(static_cast<StopReason>(r)) == name) return static_cast<StopReason>(r);
  fail("stop reason '", std::string(name), "' is unknown");
}

CmaesParameters cmaes_parameters(int n, int lambda, int mu, bool active) {
  require(n >= 1, "cmaes_parameters: dimension n = ", n, " must be >= 1");
  require(lambda >= 2, "cmaes_parameters: population lambda = ", lambda, " must be >= 2");
  require(mu >= 1 && mu <= lambda, "cmaes_parameters: parents mu = ", mu, " must be in [1, ",
          lambda, "]");
  CmaesParameters p;
  p.n = n;
  p.lambda = lambda;
  p.mu = mu;
  const double dn = n;
  std::vector<double> w(lambda);
  for (int i = 0; i < lambda; ++i) w[i] = std::log((lambda + 1) / 2.0) - std::log(i + 1.0);
  // With μ ≠ ⌊λ/2⌋ the log weights are shifted so that exactly μ are positive.
  if (mu != lambda / 2 || w[mu - 1] <= 0) {
    const double shift = std::log(mu + 0.5);
    for (int i = 0; i < lambda; ++i) w[i] = shift - std::log(i + 1.0);
  }
  double sp = 0, sp2 = 0, sn = 0, sn2 = 0;
  for (int i = 0; i < lambda; ++i) {
    if (i < mu) {
      sp += w[i];
      sp2 += w[i] * w[i];
    } else {
      sn += w[i];
      sn2 += w[i] * w[i];
    }
  }
  p.mu_eff = sp * sp / sp2;
  p.mu_eff_neg = sn2 > 0 ? sn * sn / sn2 : 0;
  const double alpha_cov = 2;
  p.c_1 = alpha_cov / ((dn + 1.3) * (dn + 1.3) + p.mu_eff);
  p.c_mu = std::min(1 - p.c_1, alpha_cov * (0.25 + p.mu_eff + 1 / p.mu_eff - 2) /
                                   ((dn + 2) * (dn + 2) + alpha_cov * p.mu_eff / 2));
  p.c_sigma = (p.mu_eff + 2) / (dn + p.mu_eff + 5);
  p.d_sigma = 1 + 2 * std::max(0.0, std::sqrt((p.mu_eff - 1) / (dn + 1)) - 1) + p.c_sigma;
  p.c_c = (4 + p.mu_eff / dn) / (dn + 4 + 2 * p.mu_eff / dn);
  p.chi_n = std::sqrt(dn) * (1 - 1 / (4 * dn) + 1 / (21 * dn * dn));
  p.weights.resize(lambda);
  double neg_scale = 0;
  if (active && sn2 > 0) {
    const double alpha_mu = 1 + p.c_1 / p.c_mu;
    const double alpha_mueff = 1 + 2 * p.mu_eff_neg / (p.mu_eff + 2);
    const double alpha_posdef = (1 - p.c_1 - p.c_mu) / (dn * p.c_mu);
    neg_scale = std::min({alpha_mu, alpha_mueff, alpha_posdef}) / -sn;
  }
  for (int i = 0; i < lambda; ++i) p.weights[i] = i < mu ? w[i] / sp : w[i] * neg_scale;
  return p;
}

namespace {

// The smooth box transform of one coordinate: identity on [l + al, u − au], quadratic on the
// margins (C¹), periodic reflection of the genotype outside [l − al, u + au].
struct BoxAxis {
  double l, u, al, au;
  double to_pheno(double y) const {
    const double lo = l - al, hi = u + au, width = hi - lo;
    if (y < lo || y > hi) {
      double r = std::fmod(y - lo, 2 * width);
      if (r < 0) r += 2 * width;
      if (r > width) r = 2 * width - r;
      y = lo + r;
    }
    if (y < l + al) return l + (y - lo) * (y - lo) / (4 * al);
    if (y > u - au) return u - (y - hi) * (y - hi) / (4 * au);
    return y;
  }
  double to_geno(double x) const {
    if (x < l + al) return l - al + std::sqrt(4 * al * (x - l));
    if (x > u - au) return u + au - std::sqrt(4 * au * (u - x));
    return x;
  }
};

BoxAxis box_axis(double l, double u) {
  const double range = u - l;
  return {l, u, std::min(range / 20, (1 + std::abs(l)) / 20),
          std::min(range / 20, (1 + std::abs(u)) / 20)};
}

double median_of(std::vector<double> v) {
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

}  // namespace

Cmaes::Cmaes(const Vector& x0, double sigma0, const CmaesOptions& options)
    : opt_(options), sigma0_(sigma0), sigma_(sigma0), rng_(options.seed) {
  const int n = static_cast<int>(x0.size());
  require(n >= 1, "Cmaes: x0 is empty (dimension 0); need at least one parameter");
  require(x0.allFinite(), "Cmaes: x0 has a non-finite entry");
  require(std::isfinite(sigma0) && sigma0 > 0, "Cmaes: sigma0 = ", sigma0,
          " must be finite and > 0");
  require(options.population == 0 || options.population >= 2,
          "Cmaes: population = ", options.population, " must be 0 (default) or >= 2");
  const int lambda = options.population > 0 ? options.population
                                            : 4 + static_cast<int>(std::floor(3 * std::log(n)));
  const int mu = options.parents > 0 ? options.parents : lambda / 2;
  require(options.parents >= 0 && mu <= lambda, "Cmaes: parents = ", options.parents,
          " must be 0 (default) or in [1, population = ", lambda, "]");
  require(options.max_evaluations >= 0, "Cmaes: max_evaluations = ", options.max_evaluations,
          " must be >= 0 (0 = unlimited)");
  require(options.max_generations >= 0, "Cmaes: max_generations = ", options.max_generations,
          " must be >= 0 (0 = unlimited)");
  require(!std::isnan(options.target), "Cmaes: target is NaN");
  for (const auto& [name, v] : {std::pair{"tol_fun", options.tol_fun}, {"tol_x", options.tol_x}})
    require(std::isfinite(v) && v >= 0, "Cmaes: ", name, " = ", v, " must be finite and >= 0");
  require(options.tol_up_sigma > 1, "Cmaes: tol_up_sigma = ", options.tol_up_sigma, " must be > 1");
  require(options.max_condition > 1, "Cmaes: max_condition = ", options.max_condition,
          " must be > 1");
  require(options.eigen_interval >= 0, "Cmaes: eigen_interval = ", options.eigen_interval,
          " must be >= 0");
  params_ = cmaes_parameters(n, lambda, mu, options.active);
  mean_ = x0;
  if (opt_.bounds) {
    const auto& b = *opt_.bounds;
    require(b.lower.size() == n && b.upper.size() == n, "Cmaes: bounds have sizes ", b.lower.size(),
            " and ", b.upper.size(), ", x0 has ", n);
    for (int i = 0; i < n; ++i) {
      require(std::isfinite(b.lower[i]) && std::isfinite(b.upper[i]) && b.lower[i] < b.upper[i],
              "Cmaes: bounds[", i, "] = [", b.lower[i], ", ", b.upper[i],
              "] must be finite with lower < upper");
      require(x0[i] >= b.lower[i] && x0[i] <= b.upper[i], "Cmaes: x0[", i, "] = ", x0[i],
              " lies outside the bounds [", b.lower[i], ", ", b.upper[i], "]");
      mean_[i] = box_axis(b.lower[i], b.upper[i]).to_geno(x0[i]);
    }
  }
  p_sigma_ = Vector::Zero(n);
  p_c_ = Vector::Zero(n);
  C_ = Matrix::Identity(n, n);
  B_ = Matrix::Identity(n, n);
  invsqrtC_ = Matrix::Identity(n, n);
  D_ = Vector::Ones(n);
  best_x_ = to_phenotype(mean_);
  if (opt_.eigen_interval > 0) {
    eigen_interval_ = opt_.eigen_interval;
  } else if (n > 40) {
    eigen_interval_ =
        std::max(1, static_cast<int>(std::ceil(1 / (10 * n * (params_.c_1 + params_.c_mu)))));
  }
}

Vector Cmaes::to_phenotype(const Vector& g) const {
  if (!opt_.bounds) return g;
  Vector x(g.size());
  for (Eigen::Index i = 0; i < g.size(); ++i)
    x[i] = box_axis(opt_.bounds->lower[i], opt_.bounds->upper[i]).to_pheno(g[i]);
  return x;
}

Vector Cmaes::mean() const {
  return to_phenotype(mean_);
}

double Cmaes::mahalanobis(const Vector& g) const {
  return (invsqrtC_ * (g - mean_)).norm() / sigma_;
}

const std::vector<Vector>& Cmaes::ask(int count) {
  require(count >= 0, "Cmaes::ask: count = ", count, " must be >= 0 (0 = population size)");
  const int k = count == 0 ? params_.lambda : count;
  const int n = params_.n;
  genotypes_.resize(k);
  phenotypes_.resize(k);
  Vector z(n);
  for (int j = 0; j < k; ++j) {
    for (int i = 0; i < n; ++i) z[i] = D_[i] * normal_(rng_);
    genotypes_[j].noalias() = mean_ + sigma_ * (B_ * z);
    phenotypes_[j] = to_phenotype(genotypes_[j]);
  }
  biased_ = false;
  return phenotypes_;
}

const std::vector<Vector>& Cmaes::ask_slots(int slots, int per_slot) {
  require(slots >= 1 && per_slot >= 1, "Cmaes::ask_slots: slots = ", slots,
          ", per_slot = ", per_slot, " must both be >= 1");
  const int n = params_.n, k = slots * per_slot;
  genotypes_.resize(k);
  phenotypes_.resize(k);
  Vector z(n);
  for (int j = 0; j < slots; ++j) {
    for (int i = 0; i < n; ++i) z[i] = normal_(rng_);
    const double r = z.norm();
    for (int c = 0; c < per_slot; ++c) {
      double len = 0;
      do {
        for (int i = 0; i < n; ++i) z[i] = normal_(rng_);
        len = z.norm();
      } while (len == 0);
      z *= r / len;
      Vector& g = genotypes_[j * per_slot + c];
      g.noalias() = mean_ + sigma_ * (B_ * D_.cwiseProduct(z));
      phenotypes_[j * per_slot + c] = to_phenotype(g);
    }
  }
  biased_ = false;
  return phenotypes_;
}

void Cmaes::keep(std::span<const int> indices, bool biased) {
  require(!genotypes_.empty(), "Cmaes::keep: no current candidate set (call ask first)");
  require(!indices.empty(), "Cmaes::keep: empty index list");
  const int k = static_cast<int>(genotypes_.size());
  std::vector<char> seen(k, 0);
  std::vector<Vector> g, x;
  for (const int i : indices) {
    require(i >= 0 && i < k, "Cmaes::keep: index ", i, " outside [0, ", k, ")");
    require(!seen[i], "Cmaes::keep: index ", i, " given twice");
    seen[i] = 1;
    g.push_back(std::move(genotypes_[i]));
    x.push_back(std::move(phenotypes_[i]));
  }
  genotypes_ = std::move(g);
  phenotypes_ = std::move(x);
  biased_ = biased_ || biased;
}

void Cmaes::update_eigen() {
  const int n = params_.n;
  C_ = (C_ + C_.transpose()).eval() * 0.5;
  Eigen::SelfAdjointEigenSolver<Matrix> es(C_);
  B_ = es.eigenvectors();
  const Vector ev = es.eigenvalues();
  const double top = std::max(ev.maxCoeff(), std::numeric_limits<double>::min());
  const double floor = top * 1e-20;
  for (int i = 0; i < n; ++i) D_[i] = std::sqrt(std::max(ev[i], floor));
  invsqrtC_.noalias() = B_ * D_.cwiseInverse().asDiagonal() * B_.transpose();
  eigen_generation_ = generations_;
}

void Cmaes::tell(std::span<const double> values) {
  const int k = static_cast<int>(genotypes_.size());
  require(k > 0, "Cmaes::tell: no current candidate set (call ask first)");
  require(static_cast<int>(values.size()) == k, "Cmaes::tell: got ", values.size(), " values for ",
          k, " candidates");
  require(k == params_.lambda, "Cmaes::tell: the told set has ", k,
          " candidates, the population size is ", params_.lambda,
          " (narrow a larger ask with keep())");
  const int n = params_.n, mu = params_.mu;
  const auto& P = params_;
  evaluations_ += k;
  ++generations_;

  // Rank: finite values ascending, non-finite last.
  std::vector<int> order(k);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const bool fa = std::isfinite(values[a]), fb = std::isfinite(values[b]);
    if (fa != fb) return fa;
    return fa && values[a] < values[b];
  });
  int finite = 0;
  for (const double v : values) finite += std::isfinite(v) ? 1 : 0;
  std::vector<double> sorted;
  sorted.reserve(finite);
  for (int r = 0; r < finite; ++r) sorted.push_back(values[order[r]]);
  if (finite == 0) {
    stop_ = StopReason::NonFiniteGeneration;
    genotypes_.clear();
    phenotypes_.clear();
    return;
  }
  if (sorted.front() < best_value_) {
    best_value_ = sorted.front();
    best_x_ = phenotypes_[order[0]];
  }

  // Steps y = (x − m) / σ in rank order; weights zero for non-finite values.
  const double clip = std::sqrt(static_cast<double>(n)) + 2.0 * n / (n + 2.0);
  std::vector<Vector> y(k);
  std::vector<double> w(k, 0.0);
  for (int r = 0; r < k; ++r) {
    y[r] = (genotypes_[order[r]] - mean_) / sigma_;
    if (r < finite) w[r] = P.weights[r];
  }
  const bool correct = biased_ && opt_.correction != PreselectionCorrection::None;
  if (correct) {
    for (auto& yr : y) {
      const double len = (invsqrtC_ * yr).norm();
      if (len > clip) yr *= clip / len;
    }
  }
  // Positive-weight step (weights over the finite top μ renormalised if some are non-finite).
  Vector yw = Vector::Zero(n);
  double wsum_pos = 0;
  for (int r = 0; r < std::min(mu, finite); ++r) {
    yw += w[r] * y[r];
    wsum_pos += w[r];
  }
  yw /= wsum_pos;
  mean_ += sigma_ * yw;  // c_m = 1

  // Step-size path.
  Vector zw = invsqrtC_ * yw;
  const double csn = std::sqrt(P.c_sigma * (2 - P.c_sigma));
  Vector step = std::sqrt(P.mu_eff) * zw;
  if (correct) {
    const double len = step.norm();
    if (len > clip) step *= clip / len;
  }
  p_sigma_ = (1 - P.c_sigma) * p_sigma_ + csn * step;
  const double ps_norm = p_sigma_.norm();
  const double hs_den = std::sqrt(1 - std::pow(1 - P.c_sigma, 2.0 * (generations_)));
  const bool h_sigma = ps_norm / hs_den < (1.4 + 2 / (n + 1.0)) * P.chi_n;
  Vector yc = std::sqrt(P.mu_eff) * yw;
  if (correct) {
    const double len = (invsqrtC_ * yc).norm();
    if (len > clip) yc *= clip / len;
  }
  p_c_ = (1 - P.c_c) * p_c_ + (h_sigma ? std::sqrt(P.c_c * (2 - P.c_c)) : 0.0) * yc;

  // Covariance: rank-one + rank-μ with active negative weights (w° rescaled).
  double wsum = 0;
  for (int r = 0; r < k; ++r) wsum += w[r];
  const double delta_h = h_sigma ? 0.0 : P.c_c * (2 - P.c_c);
  C_ *= 1 + P.c_1 * delta_h - P.c_1 - P.c_mu * wsum;
  C_.noalias() += P.c_1 * p_c_ * p_c_.transpose();
  for (int r = 0; r < k; ++r) {
    if (w[r] == 0) continue;
    double wr = w[r];
    if (wr < 0) {
      const double l2 = (invsqrtC_ * y[r]).squaredNorm();
      wr *= l2 > 0 ? n / l2 : 0.0;
    }
    C_.noalias() += P.c_mu * wr * y[r] * y[r].transpose();
  }

  // Step size (CSA).
  sigma_ *= std::exp(std::min(1.0, (P.c_sigma / P.d_sigma) * (ps_norm / P.chi_n - 1)));

  if (generations_ - eigen_generation_ >= eigen_interval_) update_eigen();
  check_stop(sorted);
  genotypes_.clear();
  phenotypes_.clear();
}

void Cmaes::check_stop(std::span<const double> sorted) {
  const int n = params_.n, lambda = params_.lambda;
  best_history_.push_back(sorted.front());
  median_history_.push_back(sorted[sorted.size() / 2]);
  stop_ = StopReason::None;
  if (best_value_ <= opt_.target) {
    stop_ = StopReason::TargetReached;
    return;
  }
  if (opt_.max_evaluations > 0 && evaluations_ >= opt_.max_evaluations) {
    stop_ = StopReason::MaxEvaluations;
    return;
  }
  if (opt_.max_generations > 0 && generations_ >= opt_.max_generations) {
    stop_ = StopReason::MaxGenerations;
    return;
  }
  if (!mean_.allFinite() || !C_.allFinite() || !std::isfinite(sigma_)) {
    stop_ = StopReason::ConditionCov;
    return;
  }
  // TolFun: recent best values and this generation within tol_fun.
  const std::size_t hist = 10 + static_cast<std::size_t>(std::ceil(30.0 * n / lambda));
  if (best_history_.size() >= hist) {
    const auto first = best_history_.end() - static_cast<std::ptrdiff_t>(hist);
    const auto [lo, hi] = std::minmax_element(first, best_history_.end());
    if (std::max(*hi, sorted.back()) - std::min(*lo, sorted.front()) < opt_.tol_fun) {
      stop_ = StopReason::TolFun;
      return;
    }
  }
  // TolX.
  bool small = true;
  for (int i = 0; i < n && small; ++i)
    small = sigma_ * std::max(std::sqrt(C_(i, i)), std::abs(p_c_[i])) < opt_.tol_x * sigma0_;
  if (small) {
    stop_ = StopReason::TolX;
    return;
  }
  if (sigma_ * D_.maxCoeff() > opt_.tol_up_sigma * sigma0_) {
    stop_ = StopReason::TolUpSigma;
    return;
  }
  const double cond = (D_.maxCoeff() / D_.minCoeff()) * (D_.maxCoeff() / D_.minCoeff());
  if (cond > opt_.max_condition) {
    stop_ = StopReason::ConditionCov;
    return;
  }
  // NoEffectAxis (one axis per generation) and NoEffectCoord.
  {
    const int i = static_cast<int>(generations_ % n);
    const Vector moved = mean_ + 0.1 * sigma_ * D_[i] * B_.col(i);
    if ((moved.array() == mean_.array()).all()) {
      stop_ = StopReason::NoEffectAxis;
      return;
    }
  }
  for (int i = 0; i < n; ++i) {
    if (mean_[i] + 0.2 * sigma_ * std::sqrt(C_(i, i)) == mean_[i]) {
      stop_ = StopReason::NoEffectCoord;
      return;
    }
  }
  // Stagnation: over the last 120 + 30n/λ generations (≥ 20 % kept), the median of the newest 20 %
  // of best and of median values is not better than the median of the oldest 20 %.
  const std::size_t stag = 120 + static_cast<std::size_t>(std::ceil(30.0 * n / lambda));
  if (best_history_.size() >= stag) {
    const std::size_t len = std::min<std::size_t>(best_history_.size(), 20000);
    const std::size_t part = std::max<std::size_t>(1, len / 5);
    auto med = [&](const std::vector<double>& h, bool newest) {
      const auto begin = newest ? h.end() - static_cast<std::ptrdiff_t>(part)
                                : h.end() - static_cast<std::ptrdiff_t>(len);
      return median_of(std::vector<double>(begin, begin + static_cast<std::ptrdiff_t>(part)));
    };
    if (med(best_history_, true) >= med(best_history_, false) &&
        med(median_history_, true) >= med(median_history_, false)) {
      stop_ = StopReason::Stagnation;
      return;
    }
  }
}

MinimizeResult minimize(const std::function<double(const Vector&)>& f, const Vector& x0,
                        double sigma0, const MinimizeOptions& options) {
  require(options.restarts >= 0, "minimize: restarts = ", options.restarts, " must be >= 0");
  MinimizeResult result;
  CmaesOptions o = options.cmaes;
  int lambda = 0;
  for (int restart = 0;; ++restart) {
    o.population = lambda;
    if (options.cmaes.max_evaluations > 0) {
      o.max_evaluations = options.cmaes.max_evaluations - result.evaluations;
      if (o.max_evaluations <= 0) break;  // budget spent exactly by the previous run
    }
    o.seed = options.cmaes.seed + static_cast<std::uint64_t>(restart) * 0x9E3779B97F4A7C15ULL;
    Cmaes es(x0, sigma0, o);
    std::vector<double> values;
    while (es.stop() == StopReason::None) {
      const auto& xs = es.ask();
      values.resize(xs.size());
      for (std::size_t i = 0; i < xs.size(); ++i) values[i] = f(xs[i]);
      es.tell(values);
    }
    result.evaluations += es.evaluations();
    if (es.best_value() < result.value) {
      result.value = es.best_value();
      result.x = es.best_x();
    }
    result.reason = es.stop();
    result.restarts = restart;
    const bool final = es.stop() == StopReason::TargetReached ||
                       es.stop() == StopReason::MaxEvaluations ||
                       es.stop() == StopReason::MaxGenerations;
    if (final || restart >= options.restarts) break;
    lambda = 2 * es.parameters().lambda;
  }
  if (result.x.size() == 0) result.x = x0;
  return result;
}

}  // namespace hemline::policy
