// The head fit (thesis 6.2.1) against a generic least-squares ellipsoid fit of the same points:
// Eigen's Levenberg–Marquardt (unsupported/NonLinearOptimization) over all nine parameters,
// residuals = the exact point–ellipsoid distances, started from the points' centroid and
// principal axes (half lengths √3 σ). Both see the head region of one virtual Kinect frame of
// each head at test seed 10001 (`hemline head study`'s trial). Prints the medians and ratio, the
// thesis fit's split (symmetry, nose, tilt, CMA-ES) and both fits' accuracy: RMSD of the
// visible upper-head points and of the mesh's upper vertices (the same vertex set for both:
// those above the thesis fit's uv-plane).
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <unsupported/Eigen/NonLinearOptimization>
#include <unsupported/Eigen/NumericalDiff>

#include "hemline/head/fit.hpp"
#include "hemline/task/head_study.hpp"
#include "ratio_reporter.hpp"

namespace {

using hemline::head::Ellipsoid;
using Vec3 = Eigen::Vector3d;

struct Case {
  hemline::task::HeadView view;
};
std::vector<Case>& cases() {
  static std::vector<Case> c;
  return c;
}

Ellipsoid from_params(const Eigen::VectorXd& x) {
  Ellipsoid e;
  e.center = x.head<3>();
  const Vec3 rv = x.segment<3>(3);
  const double angle = rv.norm();
  e.axes = angle > 0 ? Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix()
                     : Eigen::Matrix3d::Identity();
  e.a = std::exp(x[6]);
  e.b = std::exp(x[7]);
  e.c = std::exp(x[8]);
  return e;
}

struct Residuals {
  using Scalar = double;
  enum { InputsAtCompileTime = Eigen::Dynamic, ValuesAtCompileTime = Eigen::Dynamic };
  using InputType = Eigen::VectorXd;
  using ValueType = Eigen::VectorXd;
  using JacobianType = Eigen::MatrixXd;
  const std::vector<Vec3>* pts;
  int inputs() const { return 9; }
  int values() const { return static_cast<int>(pts->size()); }
  int operator()(const Eigen::VectorXd& x, Eigen::VectorXd& f) const {
    const Ellipsoid e = from_params(x);
    const Vec3 half(e.a, e.b, e.c);
    for (std::size_t i = 0; i < pts->size(); ++i)
      f[static_cast<Eigen::Index>(i)] =
          hemline::head::closest_point_local(half, hemline::head::to_local(e, (*pts)[i])).distance;
    return 0;
  }
};

// The generic fit: PCA start, LM over the nine parameters.
Ellipsoid generic_lm_fit(const std::vector<Vec3>& pts) {
  Vec3 m = Vec3::Zero();
  for (const auto& p : pts) m += p;
  m /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - m) * (p - m).transpose();
  cov /= static_cast<double>(pts.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(cov);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(0) *= -1;
  const Eigen::AngleAxisd aa(R);
  Eigen::VectorXd x(9);
  x.head<3>() = m;
  x.segment<3>(3) = aa.angle() * aa.axis();
  for (int k = 0; k < 3; ++k)
    x[6 + k] = std::log(std::sqrt(3 * std::max(es.eigenvalues()[k], 1e-8)));
  Residuals r{&pts};
  Eigen::NumericalDiff<Residuals> nd(r);
  Eigen::LevenbergMarquardt<Eigen::NumericalDiff<Residuals>> lm(nd);
  lm.parameters.maxfev = 2000;
  lm.minimize(x);
  return from_params(x);
}

void head_fit_hemline(benchmark::State& state) {
  const Case& c = cases()[static_cast<std::size_t>(state.range(0))];
  for (auto _ : state) {
    const auto f = hemline::head::fit_head(c.view.points, c.view.viewpoint);
    benchmark::DoNotOptimize(f.rmsd_m);
  }
}

void head_fit_eigen_lm(benchmark::State& state) {
  const Case& c = cases()[static_cast<std::size_t>(state.range(0))];
  for (auto _ : state) {
    const Ellipsoid e = generic_lm_fit(c.view.points);
    benchmark::DoNotOptimize(e.a);
  }
}

// 100 k points within millimetres of an oblate head-sized ellipsoid (all coordinates > 0: the
// general case), for the distance kernel.
const std::vector<Vec3>& near_points() {
  static const std::vector<Vec3> p = [] {
    std::vector<Vec3> v;
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> U(0.05, 1.5);
    std::normal_distribution<double> N(0, 0.003);
    for (int i = 0; i < 100000; ++i) {
      const double t = U(rng), f = U(rng);
      const Vec3 s(0.08 * std::sin(t) * std::cos(f), 0.1 * std::sin(t) * std::sin(f),
                   0.1 * std::cos(t));
      v.push_back(s * (1 + N(rng) / 0.1));
    }
    return v;
  }();
  return p;
}

void ellipsoid_distance_hemline(benchmark::State& state) {
  const Vec3 half(0.1, 0.1, 0.08);
  for (auto _ : state) {
    double sum = 0;
    for (const auto& p : near_points()) sum += hemline::head::closest_point_local(half, p).distance;
    benchmark::DoNotOptimize(sum);
  }
}

// Eberly's own root finder: bisection until the bracket stops shrinking (his GetRoot), the same
// bracket and closest-point formula; the general case only (every coordinate > 0, e0 ≥ e1 ≥ e2).
void ellipsoid_distance_eberly_bisection(benchmark::State& state) {
  const double e[3] = {0.1, 0.1, 0.08};
  for (auto _ : state) {
    double sum = 0;
    for (const auto& p : near_points()) {
      const double y[3] = {p.x(), p.y(), p.z()};
      const double z[3] = {y[0] / e[0], y[1] / e[1], y[2] / e[2]};
      const double g = z[0] * z[0] + z[1] * z[1] + z[2] * z[2] - 1;
      const double r[3] = {(e[0] / e[2]) * (e[0] / e[2]), (e[1] / e[2]) * (e[1] / e[2]), 1.0};
      const double n0 = r[0] * z[0], n1 = r[1] * z[1];
      double s0 = z[2] - 1, s1 = g < 0 ? 0 : std::sqrt(n0 * n0 + n1 * n1 + z[2] * z[2]) - 1, s = 0;
      for (int i = 0; i < 1100; ++i) {
        s = 0.5 * (s0 + s1);
        if (s == s0 || s == s1) break;
        const double a = n0 / (s + r[0]), b = n1 / (s + r[1]), c = z[2] / (s + 1);
        const double gs = a * a + b * b + c * c - 1;
        if (gs > 0)
          s0 = s;
        else if (gs < 0)
          s1 = s;
        else
          break;
      }
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        const double x = r[k] * y[k] / (s + r[k]);
        d2 += (x - y[k]) * (x - y[k]);
      }
      sum += std::sqrt(d2);
    }
    benchmark::DoNotOptimize(sum);
  }
}

}  // namespace

int main(int argc, char** argv) {
  hemline::task::HeadStudyOptions o;
  const char* env = std::getenv("HEMLINE_SHARED_DATA");
  o.shared_data = env != nullptr ? env : HEMLINE_DEFAULT_SHARED_DATA;
  try {
    for (const auto& h : hemline::task::head_model_names())
      cases().push_back({hemline::task::head_view(o, h, o.first_seed)});
  } catch (const std::exception& e) {
    std::printf("head_bench: the head fits skipped (%s)\n", e.what());
    cases().clear();
  }
  benchmark::RegisterBenchmark("ellipsoid_distance_100k/hemline", ellipsoid_distance_hemline)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->ReportAggregatesOnly(true);
  benchmark::RegisterBenchmark("ellipsoid_distance_100k/eberly_bisection",
                               ellipsoid_distance_eberly_bisection)
      ->Unit(benchmark::kMillisecond)
      ->Repetitions(5)
      ->ReportAggregatesOnly(true);
  const auto names = hemline::task::head_model_names();
  for (std::size_t k = 0; k < cases().size(); ++k) {
    benchmark::RegisterBenchmark(("head_fit_" + names[k] + "/hemline").c_str(), head_fit_hemline)
        ->Arg(static_cast<int>(k))
        ->Unit(benchmark::kMillisecond)
        ->Repetitions(5)
        ->ReportAggregatesOnly(true);
    benchmark::RegisterBenchmark(("head_fit_" + names[k] + "/eigen_lm").c_str(), head_fit_eigen_lm)
        ->Arg(static_cast<int>(k))
        ->Unit(benchmark::kMillisecond)
        ->Repetitions(3)
        ->Iterations(1)
        ->ReportAggregatesOnly(true);
  }
  const int rc = hemline::bench::run_with_ratios(argc, argv);
  std::printf("\naccuracy (mm) and the thesis fit's split (ms, one run each)\n");
  for (std::size_t k = 0; k < cases().size(); ++k) {
    const auto& v = cases()[k].view;
    const auto f = hemline::head::fit_head(v.points, v.viewpoint);
    if (!f.ok()) {
      std::printf("  %-18s thesis fit: %s\n", names[k].c_str(),
                  std::string(hemline::head::to_string(f.status)).c_str());
      continue;
    }
    const Ellipsoid g = generic_lm_fit(v.points);
    const auto upper = hemline::head::upper_points(v.points, f.ellipsoid);
    const auto mesh_upper = hemline::head::upper_points(v.mesh.vertices, f.ellipsoid);
    std::printf(
        "  %-18s visible upper: hemline %.2f, eigen_lm %.2f; all visible: hemline %.2f, eigen_lm "
        "%.2f; mesh upper: hemline %.2f, eigen_lm %.2f; eigen_lm a b c = %.0f %.0f %.0f\n",
        names[k].c_str(), 1000 * hemline::head::rmsd(upper, f.ellipsoid),
        1000 * hemline::head::rmsd(upper, g), 1000 * hemline::head::rmsd(v.points, f.ellipsoid),
        1000 * hemline::head::rmsd(v.points, g),
        1000 * hemline::head::rmsd(mesh_upper, f.ellipsoid),
        1000 * hemline::head::rmsd(mesh_upper, g), 1000 * g.a, 1000 * g.b, 1000 * g.c);
    std::printf("  %-18s split: symmetry %.1f, nose %.1f, tilt %.1f, CMA-ES %.1f ms\n", "",
                f.symmetry_ms, f.nose_ms, f.alpha_ms, f.cmaes_ms);
  }
  return rc;
}
