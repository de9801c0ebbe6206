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

}  // namespace

int main(int argc, char** argv) {
  hemline::task::HeadStudyOptions o;
  try {
    for (const auto& h : hemline::task::head_model_names())
      cases().push_back({hemline::task::head_view(o, h, o.first_seed)});
  } catch (const std::exception& e) {
    std::printf("head_bench: skipped (%s)\n", e.what());
    return 0;
  }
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
