#include "hemline/model/experiments.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "hemline/core/error.hpp"
#include "hemline/topology/curves.hpp"

namespace hemline::model {

std::vector<double> internal_angles(const std::vector<Vec3>& l) {
  std::vector<double> a;
  const std::size_t n = l.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec3 u = (l[(i + n - 1) % n] - l[i]).normalized(),
               v = (l[(i + 1) % n] - l[i]).normalized();
    a.push_back(std::acos(std::clamp(u.dot(v), -1.0, 1.0)));
  }
  return a;
}

double planarity_rms(const std::vector<Vec3>& l) {
  Vec3 m = Vec3::Zero();
  for (const auto& p : l) m += p;
  m /= static_cast<double>(l.size());
  const Vec3 n = topology::area_vector(l).normalized();
  double s = 0;
  for (const auto& p : l) s += std::pow(n.dot(p - m), 2);
  return std::sqrt(s / static_cast<double>(l.size()));
}

namespace {
void measure(ExperimentResult& r, bool after) {
  const auto& l = after ? r.after : r.before;
  const auto a = internal_angles(l);
  const double mn = *std::min_element(a.begin(), a.end());
  const double mean = std::accumulate(a.begin(), a.end(), 0.0) / static_cast<double>(a.size());
  const double wr = topology::writhe(l), pr = planarity_rms(l), L = topology::arc_length(l);
  if (after) {
    r.min_angle_after = mn;
    r.mean_angle_after = mean;
    r.writhe_after = wr;
    r.planarity_rms_after = pr;
    r.length_after = L;
  } else {
    r.min_angle_before = mn;
    r.mean_angle_before = mean;
    r.writhe_before = wr;
    r.planarity_rms_before = pr;
    r.length_before = L;
  }
}

AbcmParams only_distance() {
  AbcmParams p;
  p.smoothness = p.self_avoid = p.planarity = p.writhe = false;
  return p;
}
}  // namespace

ExperimentResult smoothness_experiment(int iterations) {
  std::vector<Vec3> rect;
  for (int i = 0; i < 20; ++i) rect.emplace_back(0.01 * i, 0, 0);
  for (int i = 0; i < 10; ++i) rect.emplace_back(0.2, 0.01 * i, 0);
  for (int i = 0; i < 20; ++i) rect.emplace_back(0.2 - 0.01 * i, 0.1, 0);
  for (int i = 0; i < 10; ++i) rect.emplace_back(0, 0.1 - 0.01 * i, 0);
  ConstraintSystem s;
  AbcmParams p = only_distance();
  p.smoothness = true;
  p.k_smooth = 0.8;
  const Abcm a = add_abcm(s, rect, p);
  ExperimentResult r;
  r.name = "fig5.2_smoothness";
  r.before = rect;
  r.iterations = iterations;
  r.target_angle = (a.count - 2.0) / a.count * std::numbers::pi * 0.8;
  s.project(iterations);
  r.after = a.points(s);
  measure(r, false);
  measure(r, true);
  return r;
}

std::vector<Vec3> coiled_loop(double target, int n) {
  auto make = [n](double r) {
    std::vector<Vec3> l;
    const double R = 0.5 / (2 * std::numbers::pi);  // rim length ≈ 0.5 m before coiling
    for (int i = 0; i < n; ++i) {
      const double t = 2 * std::numbers::pi * i / n;
      l.emplace_back(R * (1 + r * std::cos(2 * t)) * std::cos(t),
                     R * (1 + r * std::cos(2 * t)) * std::sin(t), -R * r * std::sin(2 * t));
    }
    return l;
  };
  double lo = 0.0, hi = 1.0;  // writhe grows monotonically from 0 over this range
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    (topology::writhe(make(mid)) < target ? lo : hi) = mid;
  }
  return make(0.5 * (lo + hi));
}

void EntanglementOptions::validate() const {
  require(std::isfinite(c_plan_c) && c_plan_c > 0 && c_plan_c <= 1,
          "EntanglementOptions: c_plan_c = ", c_plan_c, " must lie in (0, 1]");
  require(std::isfinite(k_plan) && k_plan >= 0 && k_plan <= 1,
          "EntanglementOptions: k_plan = ", k_plan, " must lie in [0, 1]");
  require(coil_points >= 8, "EntanglementOptions: coil_points = ", coil_points, " must be >= 8");
}

std::vector<ExperimentResult> entanglement_experiments(int iterations,
                                                       const EntanglementOptions& o) {
  o.validate();
  const std::vector<Vec3> coil = coiled_loop(0.74, o.coil_points);
  std::vector<ExperimentResult> out;
  struct Case {
    const char* name;
    bool writhe, planarity;
    double d_writhe, c_writhe, c_plan;
  };
  for (const Case& c : {Case{"fig5.3b_writhe", true, false, 0.5, 1.0, 0.0},
                        Case{"fig5.3c_planarity", false, true, 0, 0, o.c_plan_c},
                        Case{"fig5.3d_writhe_planarity", true, true, 0.0, 0.75, 0.05}}) {
    ConstraintSystem s;
    AbcmParams p = only_distance();
    p.writhe = c.writhe;
    p.d_writhe = c.d_writhe;
    p.c_writhe = c.c_writhe;
    p.planarity = c.planarity;
    p.k_plan = o.k_plan;
    p.c_planarity = c.c_plan;
    const Abcm a = add_abcm(s, coil, p);
    ExperimentResult r;
    r.name = c.name;
    r.before = coil;
    r.iterations = iterations;
    s.project(iterations);
    r.after = a.points(s);
    measure(r, false);
    measure(r, true);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace hemline::model
