#include "hemline/policy/surrogate.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

#include "hemline/core/error.hpp"

namespace hemline::policy {

KnnSurrogate::KnnSurrogate(int k, std::size_t max_archive) : k_(k), max_archive_(max_archive) {
  require(k >= 1, "KnnSurrogate: k = ", k, " must be >= 1");
}

void KnnSurrogate::add(const Vector& x, double value) {
  require(x.allFinite(), "KnnSurrogate::add: x has a non-finite entry");
  require(points_.empty() || x.size() == points_.front().size(), "KnnSurrogate::add: x has ",
          x.size(), " entries, the archive ", points_.empty() ? 0 : points_.front().size());
  if (!std::isfinite(value)) return;
  points_.push_back(x);
  mapped_.push_back(metric_.size() ? Vector(metric_ * x) : x);
  values_.push_back(value);
  if (max_archive_ > 0 && points_.size() > max_archive_) {
    points_.erase(points_.begin());
    mapped_.erase(mapped_.begin());
    values_.erase(values_.begin());
  }
}

void KnnSurrogate::set_metric(const Matrix& M) {
  require(!points_.empty(),
          "KnnSurrogate::set_metric: the archive is empty (its dimension is unknown)");
  const auto n = points_.front().size();
  require(M.rows() == n && M.cols() == n, "KnnSurrogate::set_metric: M is ", M.rows(), " x ",
          M.cols(), ", the archive has dimension ", n);
  require(M.allFinite(), "KnnSurrogate::set_metric: M has a non-finite entry");
  metric_ = M;
  for (std::size_t i = 0; i < points_.size(); ++i) mapped_[i].noalias() = metric_ * points_[i];
}

double KnnSurrogate::predict(const Vector& x) const {
  require(!points_.empty(), "KnnSurrogate::predict: the archive is empty");
  require(x.size() == points_.front().size(), "KnnSurrogate::predict: x has ", x.size(),
          " entries, the archive ", points_.front().size());
  // Max-heap of the k smallest (distance², index).
  const Vector mx = metric_.size() ? Vector(metric_ * x) : x;
  std::priority_queue<std::pair<double, std::size_t>> heap;
  for (std::size_t i = 0; i < mapped_.size(); ++i) {
    const double d = (mapped_[i] - mx).squaredNorm();
    if (static_cast<int>(heap.size()) < k_) {
      heap.emplace(d, i);
    } else if (d < heap.top().first) {
      heap.pop();
      heap.emplace(d, i);
    }
  }
  double sum = 0;
  const auto count = static_cast<double>(heap.size());
  while (!heap.empty()) {
    sum += values_[heap.top().second];
    heap.pop();
  }
  return sum / count;
}

SurrogateCmaes::SurrogateCmaes(const Vector& x0, double sigma0, const CmaesOptions& cmaes,
                               const SurrogateOptions& surrogate)
    : es_(x0, sigma0, cmaes),
      opt_(surrogate),
      model_(surrogate.k, surrogate.max_archive),
      rng_(cmaes.seed ^ 0x5DEECE66DULL) {
  const int lambda = es_.parameters().lambda;
  require(surrogate.preselect == 0 || surrogate.preselect > lambda,
          "SurrogateCmaes: preselect = ", surrogate.preselect,
          " must be 0 (off) or larger than the population size ", lambda);
  require(surrogate.preselect_share > 0 && surrogate.preselect_share <= 1,
          "SurrogateCmaes: preselect_share = ", surrogate.preselect_share, " must be in (0, 1]");
  require(surrogate.replace_share >= 0 && surrogate.replace_share < 1,
          "SurrogateCmaes: replace_share = ", surrogate.replace_share, " must be in [0, 1)");
}

const std::vector<Vector>& SurrogateCmaes::ask() {
  const int lambda = es_.parameters().lambda;
  const bool model_ready =
      static_cast<int>(model_.size()) >= lambda && !(tau_ < opt_.min_rank_correlation);
  if (model_ready && opt_.metric == SurrogateMetric::Mahalanobis)
    model_.set_metric(es_.inverse_sqrt_covariance() / es_.sigma());
  if (opt_.preselect > 0 && model_ready && opt_.mode == PreselectionMode::LengthPreserving) {
    const int per = (opt_.preselect + lambda - 1) / lambda;
    es_.ask_slots(lambda, per);
    std::vector<int> idx(lambda);
    for (int j = 0; j < lambda; ++j) {
      double best = std::numeric_limits<double>::infinity();
      idx[j] = j * per;
      for (int c = 0; c < per; ++c) {
        const double v = model_.predict(es_.current_genotypes()[j * per + c]);
        if (v < best) {
          best = v;
          idx[j] = j * per + c;
        }
      }
    }
    es_.keep(idx, true);
  } else if (opt_.preselect > 0 && model_ready) {
    const auto& cand = es_.ask(opt_.preselect);
    const int chosen = std::max(1, static_cast<int>(std::lround(opt_.preselect_share * lambda)));
    const int free = lambda - chosen;  // the first `free` draws are kept as they are
    std::vector<double> pred(cand.size());
    for (std::size_t i = free; i < cand.size(); ++i)
      pred[i] = model_.predict(es_.current_genotypes()[i]);
    std::vector<int> idx(cand.size() - free);
    std::iota(idx.begin(), idx.end(), free);
    std::stable_sort(idx.begin(), idx.end(), [&](int a, int b) { return pred[a] < pred[b]; });
    idx.resize(chosen);
    for (int i = 0; i < free; ++i) idx.push_back(i);
    es_.keep(idx, true);
  } else {
    es_.ask();
  }
  // The told set is es_'s current set; choose which members get a real evaluation.
  const auto& set = es_.current_set();
  int replaced = model_ready ? static_cast<int>(std::lround(opt_.replace_share * lambda)) : 0;
  std::vector<int> order(lambda);
  std::iota(order.begin(), order.end(), 0);
  std::shuffle(order.begin(), order.end(), rng_);
  std::vector<char> is_model(lambda, 0);
  for (int i = 0; i < replaced; ++i) is_model[order[i]] = 1;
  set_values_.assign(lambda, 0.0);
  real_.clear();
  real_index_.clear();
  for (int i = 0; i < lambda; ++i) {
    if (is_model[i]) {
      set_values_[i] = model_.predict(es_.current_genotypes()[i]);
    } else {
      real_.push_back(set[i]);
      real_index_.push_back(i);
    }
  }
  return real_;
}

void SurrogateCmaes::tell(std::span<const double> values) {
  require(values.size() == real_.size(), "SurrogateCmaes::tell: got ", values.size(),
          " values for ", real_.size(), " candidates");
  const bool uses_model = opt_.preselect > 0 || opt_.replace_share > 0;
  if (!uses_model) {  // plain Active-CMA-ES: no archive to keep
    for (std::size_t j = 0; j < values.size(); ++j) set_values_[real_index_[j]] = values[j];
    real_evaluations_ += static_cast<long>(values.size());
    es_.tell(set_values_);
    real_.clear();
    return;
  }
  if (static_cast<int>(model_.size()) >= es_.parameters().lambda) {
    std::vector<double> pred, truth;
    for (std::size_t j = 0; j < values.size(); ++j) {
      if (!std::isfinite(values[j])) continue;
      pred.push_back(model_.predict(es_.current_genotypes()[real_index_[j]]));
      truth.push_back(values[j]);
    }
    tau_ = kendall_tau(pred, truth);
  }
  for (std::size_t j = 0; j < values.size(); ++j) {
    set_values_[real_index_[j]] = values[j];
    model_.add(es_.current_genotypes()[real_index_[j]], values[j]);
  }
  real_evaluations_ += static_cast<long>(values.size());
  es_.tell(set_values_);
  real_.clear();
}

double kendall_tau(std::span<const double> a, std::span<const double> b) {
  require(a.size() == b.size(), "kendall_tau: sequences of lengths ", a.size(), " and ", b.size());
  const std::size_t n = a.size();
  if (n < 2) return 0;
  double s = 0;
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double x = (a[i] - a[j]) * (b[i] - b[j]);
      s += x > 0 ? 1 : (x < 0 ? -1 : 0);
    }
  return s / (0.5 * static_cast<double>(n) * static_cast<double>(n - 1));
}

}  // namespace hemline::policy
