#include "hemline/vision/corners.hpp"

#include <algorithm>
#include <cmath>

#include "hemline/core/error.hpp"
#include "hemline/core/polyline.hpp"

namespace hemline::vision {
namespace {

void check_curve(const std::vector<Eigen::Vector2d>& c, std::size_t min_points, const char* who) {
  require(c.size() >= min_points, who, ": need at least ", min_points, " curve points, got ",
          c.size());
  for (std::size_t i = 0; i < c.size(); ++i)
    require(c[i].allFinite(), who, ": curve point ", i, " is not finite");
}

}  // namespace

void CssOptions::validate(const char* who) const {
  require(std::isfinite(sigma) && sigma > 0, who, ": CSS sigma ", sigma, " must be > 0");
  require(std::isfinite(threshold_ratio) && threshold_ratio >= 0, who, ": CSS threshold ratio ",
          threshold_ratio, " must be >= 0");
  require(std::isfinite(max_angle_deg) && max_angle_deg > 0 && max_angle_deg <= 180, who,
          ": CSS max angle ", max_angle_deg, " must be in (0, 180] degrees");
  require(std::isfinite(min_curvature) && min_curvature >= 0, who, ": CSS min curvature ",
          min_curvature, " must be >= 0");
  require(angle_support >= 1, who, ": CSS angle support ", angle_support, " must be >= 1");
}

std::vector<Eigen::Vector2d> resample_closed(const std::vector<Eigen::Vector2d>& curve,
                                             double spacing) {
  return resample_closed_polyline(std::span<const Eigen::Vector2d>(curve), spacing, 8,
                                  "resample_closed");
}

std::vector<double> curvature(const std::vector<Eigen::Vector2d>& curve, double sigma) {
  check_curve(curve, 3, "curvature");
  require(std::isfinite(sigma) && sigma > 0, "curvature: sigma ", sigma, " must be > 0");
  const int n = static_cast<int>(curve.size());
  const int w = std::max(1, static_cast<int>(std::ceil(4 * sigma)));
  // Gaussian first and second derivative kernels (normalised so that they are exact on
  // quadratics: Σ g1(k) k = −1 for the convolution below, Σ g2(k) k² = 2).
  std::vector<double> g0(2 * w + 1), g1(2 * w + 1), g2(2 * w + 1);
  double s0 = 0;
  for (int k = -w; k <= w; ++k) s0 += g0[k + w] = std::exp(-0.5 * k * k / (sigma * sigma));
  double m1 = 0;
  for (int k = -w; k <= w; ++k) {
    g0[k + w] /= s0;
    g1[k + w] = -k * g0[k + w];
    m1 += g1[k + w] * k;
    g2[k + w] = (k * k - sigma * sigma) * g0[k + w];
  }
  // g2 made exact on constants (Σ g2 = 0), then scaled so that Σ g2(k) k² = 2.
  double mean2 = 0, sg2 = 0;
  for (double v : g2) sg2 += v;
  for (int k = -w; k <= w; ++k) {
    g2[k + w] -= sg2 * g0[k + w];
    mean2 += g2[k + w] * k * k;
  }
  for (auto& v : g1) v /= -m1;        // Σ g1(k) k = -1: x'(i) = Σ g1(k) x(i − k)
  for (auto& v : g2) v /= mean2 / 2;  // Σ g2(k) k² = 2: x''(i) = Σ g2(k) x(i − k)
  std::vector<double> kappa(n);
  for (int i = 0; i < n; ++i) {
    Eigen::Vector2d d1 = Eigen::Vector2d::Zero(), d2 = Eigen::Vector2d::Zero();
    for (int k = -w; k <= w; ++k) {
      const Eigen::Vector2d& p = curve[((i - k) % n + n) % n];
      d1 += g1[k + w] * p;
      d2 += g2[k + w] * p;
    }
    const double sp = d1.squaredNorm();
    kappa[i] = sp > 0 ? (d1.x() * d2.y() - d1.y() * d2.x()) / (sp * std::sqrt(sp)) : 0.0;
  }
  return kappa;
}

std::vector<int> css_corners(const std::vector<Eigen::Vector2d>& curve, const CssOptions& o) {
  check_curve(curve, 8, "css_corners");
  o.validate("css_corners");
  const int n = static_cast<int>(curve.size());
  const std::vector<double> kappa = curvature(curve, o.sigma);
  std::vector<double> a(n);
  for (int i = 0; i < n; ++i) a[i] = std::abs(kappa[i]);
  auto at = [&](int i) { return a[((i % n) + n) % n]; };
  // Local maxima (plateaus count once, at their first sample) and minima of |κ|.
  std::vector<int> maxima, minima;
  for (int i = 0; i < n; ++i) {
    if (at(i) > at(i - 1) && at(i) >= at(i + 1)) maxima.push_back(i);
    if (at(i) < at(i - 1) && at(i) <= at(i + 1)) minima.push_back(i);
  }
  if (maxima.empty() || minima.empty()) return {};
  std::vector<int> corners;
  for (int c : maxima) {
    // ROS: from the previous to the next curvature minimum (cyclically).
    auto next = std::upper_bound(minima.begin(), minima.end(), c);
    const int right = next == minima.end() ? minima.front() + n : *next;
    const int left = next == minima.begin() ? minima.back() - n : *(next - 1);
    double mean = 0;
    for (int i = left; i <= right; ++i) mean += at(i);
    mean /= right - left + 1;
    if (a[c] < o.threshold_ratio * mean || a[c] < o.min_curvature) continue;
    // Angle between the two arms: mean unit directions to the angle_support samples on either
    // side. (He & Yung measure it within the ROS; on noisy pixel outlines the ROS of a noise
    // maximum is one or two samples long, and so is its arm, so that any angle can come out.)
    const int kl = o.angle_support, kr = o.angle_support;
    Eigen::Vector2d dl = Eigen::Vector2d::Zero(), dr = Eigen::Vector2d::Zero();
    for (int k = 1; k <= kl; ++k) {
      const Eigen::Vector2d d = curve[((c - k) % n + n) % n] - curve[c];
      if (d.norm() > 0) dl += d.normalized();
    }
    for (int k = 1; k <= kr; ++k) {
      const Eigen::Vector2d d = curve[(c + k) % n] - curve[c];
      if (d.norm() > 0) dr += d.normalized();
    }
    if (dl.norm() == 0 || dr.norm() == 0) continue;
    const double cosang = std::clamp(dl.normalized().dot(dr.normalized()), -1.0, 1.0);
    if (std::acos(cosang) * 180 / M_PI > o.max_angle_deg) continue;
    corners.push_back(c);
  }
  return corners;
}

std::vector<Eigen::Vector2d> refine_corners(const std::vector<Eigen::Vector2d>& curve,
                                            const std::vector<int>& corners, int skip,
                                            double max_angle_deg, double max_shift) {
  check_curve(curve, 3, "refine_corners");
  require(skip >= 0 && std::isfinite(max_angle_deg) && std::isfinite(max_shift) && max_shift >= 0,
          "refine_corners: skip >= 0 and finite max angle / shift >= 0 required");
  const int n = static_cast<int>(curve.size());
  const int m = static_cast<int>(corners.size());
  for (int c : corners)
    require(c >= 0 && c < n, "refine_corners: corner index ", c, " out of range");
  std::vector<Eigen::Vector2d> out;
  for (int c : corners) out.push_back(curve[c]);
  if (m < 3) return out;
  // Line through the samples strictly between corners a and b (cyclic), `skip` dropped per end.
  struct Line {
    bool ok = false;
    Eigen::Vector2d point, dir;
  };
  auto fit = [&](int a, int b) {
    Line l;
    const int len = ((b - a) % n + n) % n;
    const int first = skip + 1, last = len - skip - 1;
    if (last - first + 1 < 3) return l;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (int k = first; k <= last; ++k) mean += curve[(a + k) % n];
    mean /= last - first + 1;
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (int k = first; k <= last; ++k) {
      const Eigen::Vector2d d = curve[(a + k) % n] - mean;
      C += d * d.transpose();
    }
    // Principal direction of a 2 × 2 covariance, in closed form.
    const double ang = 0.5 * std::atan2(2 * C(0, 1), C(0, 0) - C(1, 1));
    l.ok = true;
    l.point = mean;
    l.dir = Eigen::Vector2d(std::cos(ang), std::sin(ang));
    return l;
  };
  std::vector<Line> arms(m);  // arm k: from corner k to corner k + 1
  for (int k = 0; k < m; ++k) arms[k] = fit(corners[k], corners[(k + 1) % m]);
  for (int k = 0; k < m; ++k) {
    const Line& in = arms[(k + m - 1) % m];
    const Line& outl = arms[k];
    if (!in.ok || !outl.ok) continue;
    const double det = in.dir.x() * (-outl.dir.y()) - in.dir.y() * (-outl.dir.x());
    const double angle =
        180 - std::acos(std::min(1.0, std::abs(in.dir.dot(outl.dir)))) * 180 / M_PI;
    if (std::abs(det) < 1e-12 || angle > max_angle_deg) continue;
    // in.point + s in.dir = outl.point + t outl.dir
    const Eigen::Vector2d r = outl.point - in.point;
    const double s = (r.x() * (-outl.dir.y()) - r.y() * (-outl.dir.x())) / det;
    const Eigen::Vector2d q = in.point + s * in.dir;
    if ((q - curve[corners[k]]).norm() <= max_shift) out[k] = q;
  }
  return out;
}

std::vector<Eigen::Vector2d> corner_polygon(const std::vector<Eigen::Vector2d>& curve,
                                            const CssOptions& options, bool refine,
                                            double max_shift) {
  const std::vector<int> corners = css_corners(curve, options);
  if (refine)
    return refine_corners(curve, corners, static_cast<int>(std::ceil(3 * options.sigma)),
                          options.max_angle_deg, max_shift);
  std::vector<Eigen::Vector2d> out;
  for (int c : corners) out.push_back(curve[c]);
  return out;
}

}  // namespace hemline::vision
