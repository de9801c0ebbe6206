#include "hemline/detect/grasp.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "hemline/core/error.hpp"
#include "json_util.hpp"

namespace hemline::detect {
namespace {

using detail::json_vec3;

constexpr double kPi = 3.14159265358979323846;

bool unit_like(const Eigen::Vector3d& v) {
  return v.allFinite() && v.norm() > 1e-9;
}

// The q-quantile (0..1) of v (copied; v non-empty).
double quantile(std::vector<double> v, double q) {
  const std::size_t k = std::min(v.size() - 1, static_cast<std::size_t>(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return v[k];
}

nlohmann::json pose(const Eigen::Isometry3d& X) {
  const Eigen::Quaterniond q(X.linear());
  return {{"position", json_vec3(X.translation())},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}}};
}

}  // namespace

const char* to_string(OpeningEnd e) {
  switch (e) {
    case OpeningEnd::AsComputed:
      return "as_computed";
    case OpeningEnd::Wider:
      return "wider";
    case OpeningEnd::Narrower:
      return "narrower";
  }
  return "?";
}

OpeningEnd parse_opening_end(const std::string& name) {
  for (OpeningEnd e : {OpeningEnd::AsComputed, OpeningEnd::Wider, OpeningEnd::Narrower})
    if (name == to_string(e)) return e;
  fail("opening end '", name, "' is not one of as_computed, wider, narrower");
}

void InitialGraspOptions::validate(const std::string& who) const {
  require(unit_like(up) && unit_like(left), who, ": up and left must be finite, non-zero vectors");
  require(std::abs(up.normalized().dot(left.normalized())) < 0.99, who,
          ": left must not be parallel to up");
  require(std::isfinite(line_distance_m) && line_distance_m > 0, who,
          ": line distance must be > 0 (got ", line_distance_m, ")");
  require(std::isfinite(pre_grasp_m) && pre_grasp_m >= 0, who, ": pre-grasp distance must be >= 0");
  require(std::isfinite(line_offset) && line_offset >= 0, who, ": line offset must be >= 0 (got ",
          line_offset, ")");
  require(std::isfinite(grasp_depth_m) && grasp_depth_m >= 0, who, ": grasp depth must be >= 0");
  require(std::isfinite(end_fraction) && end_fraction > 0 && end_fraction <= 0.5, who,
          ": end fraction must lie in (0, 0.5] (got ", end_fraction, ")");
}

InitialGrasp initial_grasp(const std::vector<Eigen::Vector3d>& points,
                           const InitialGraspOptions& options) {
  const std::string who = "initial_grasp";
  options.validate(who);
  require(points.size() >= 10, who, ": needs at least 10 garment points (got ", points.size(), ")");
  for (std::size_t i = 0; i < points.size(); ++i)
    require(points[i].allFinite(), who, ": point ", i, " is not finite");
  const Eigen::Vector3d up = options.up.normalized();
  const Eigen::Vector3d e1 = (options.left - options.left.dot(up) * up).normalized();
  const Eigen::Vector3d e2 = up.cross(e1);

  InitialGrasp g;
  const std::size_t n = points.size();
  std::vector<Eigen::Vector2d> q(n);
  Eigen::Vector2d mu = Eigen::Vector2d::Zero();
  double h_mean = 0;
  for (std::size_t i = 0; i < n; ++i) {
    q[i] = {points[i].dot(e1), points[i].dot(e2)};
    mu += q[i];
    h_mean += points[i].dot(up);
  }
  mu /= static_cast<double>(n);
  h_mean /= static_cast<double>(n);
  Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
  for (const auto& p : q) C += (p - mu) * (p - mu).transpose();
  C /= static_cast<double>(n);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);  // ascending eigenvalues
  g.lambda1 = std::max(0.0, es.eigenvalues()(1));
  g.lambda2 = std::max(0.0, es.eigenvalues()(0));
  Eigen::Vector2d v1 = es.eigenvectors().col(1);
  // Width profile: the spread along v₂ of the points in each end's share of the v₁ extent
  // (5 %–95 % quantiles, so stray points do not decide).
  auto widths = [&](const Eigen::Vector2d& d) {
    const Eigen::Vector2d d2(-d.y(), d.x());
    double smin = std::numeric_limits<double>::infinity(), smax = -smin;
    for (const auto& p : q) {
      const double s = (p - mu).dot(d);
      smin = std::min(smin, s);
      smax = std::max(smax, s);
    }
    const double cut = options.end_fraction * (smax - smin);
    std::vector<double> hi, lo;
    for (const auto& p : q) {
      const double s = (p - mu).dot(d), t = (p - mu).dot(d2);
      if (s >= smax - cut) hi.push_back(t);
      if (s <= smin + cut) lo.push_back(t);
    }
    auto w = [](const std::vector<double>& v) {
      return v.size() < 2 ? 0.0 : quantile(v, 0.95) - quantile(v, 0.05);
    };
    return std::pair{w(hi), w(lo)};
  };
  auto [w_hi, w_lo] = widths(v1);
  if ((options.opening_end == OpeningEnd::Wider && w_hi < w_lo) ||
      (options.opening_end == OpeningEnd::Narrower && w_hi > w_lo)) {
    v1 = -v1;
    std::swap(w_hi, w_lo);
    g.flipped = true;
  }
  g.width_v1_end = w_hi;
  g.width_other_end = w_lo;
  const Eigen::Vector2d v2(-v1.y(), v1.x());
  g.v1 = v1.x() * e1 + v1.y() * e2;
  g.v2 = v2.x() * e1 + v2.y() * e2;
  g.mean = mu.x() * e1 + mu.y() * e2 + h_mean * up;

  // Eq. 4.15: the line at s = ½√λ₁ along v₁ (line_offset); the highest point within the
  // distance of it.
  const double s_line = options.line_offset * std::sqrt(g.lambda1);
  int best = -1;
  double best_h = -std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < n; ++i) {
    if (std::abs((q[i] - mu).dot(v1) - s_line) > options.line_distance_m) continue;
    ++g.line_points;
    const double h = points[i].dot(up);
    if (h > best_h) {
      best_h = h;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) {
    g.message = "no garment point within " + std::to_string(options.line_distance_m) +
                " m of the grasp line (eq. 4.15)";
    return g;
  }
  g.found = true;
  g.position = points[static_cast<std::size_t>(best)] - options.grasp_depth_m * up;
  g.approach = -up;
  g.orientation = -g.v1;
  g.hand = g.orientation.dot(e1) >= 0 ? robot::Hand::Left : robot::Hand::Right;
  g.grasp = robot::grasp_pose(g.position, g.approach, g.orientation);
  g.pre_grasp =
      robot::grasp_pose(g.position - options.pre_grasp_m * g.approach, g.approach, g.orientation);
  return g;
}

Eigen::Isometry3d post_grasp_pose(const InitialGrasp& grasp, const Eigen::Vector3d& position,
                                  const Eigen::Vector3d& face, const Eigen::Vector3d& up) {
  const std::string who = "post_grasp_pose";
  require(position.allFinite() && unit_like(face) && unit_like(up), who,
          ": position, face and up must be finite (face and up non-zero)");
  const Eigen::Vector3d u = up.normalized();
  const Eigen::Vector3d v1 = grasp.v1 - grasp.v1.dot(u) * u;
  const Eigen::Vector3d f = face - face.dot(u) * u;
  require(v1.norm() > 1e-9 && f.norm() > 1e-9, who,
          ": the opening direction and the face direction must not lie along up");
  const double angle = std::atan2(u.dot(v1.cross(f)), v1.dot(f));
  Eigen::Isometry3d X = grasp.grasp;
  X.linear() = Eigen::AngleAxisd(angle, u).toRotationMatrix() * X.linear();
  X.translation() = position;
  return X;
}

void BoundaryGraspOptions::validate(const std::string& who) const {
  require(std::isfinite(segment_length_m) && segment_length_m > 0, who,
          ": segment length must be > 0 (got ", segment_length_m, ")");
  require(std::isfinite(alpha_curv) && std::isfinite(alpha_dist) && std::isfinite(alpha_orient) &&
              alpha_curv >= 0 && alpha_dist >= 0 && alpha_orient >= 0,
          who, ": the weights α must be finite and >= 0");
  require(std::isfinite(grasp_distance_m) && grasp_distance_m >= 0, who,
          ": grasp distance must be >= 0");
  require(std::isfinite(max_approach_tilt_deg) && max_approach_tilt_deg >= 0 &&
              max_approach_tilt_deg <= 90,
          who, ": the approach tilt limit must lie in [0, 90] degrees");
  require(unit_like(up), who, ": up must be a finite, non-zero vector");
  require(std::isfinite(plane_inlier_m) && plane_inlier_m > 0 && plane_iterations > 0, who,
          ": plane inlier distance and iterations must be > 0");
}

BoundaryGraspPlanner::BoundaryGraspPlanner(robot::Hand hand, const Eigen::Vector3d& robot_point,
                                           const Eigen::Vector3d& camera_point,
                                           const BoundaryGraspOptions& options)
    : hand_(hand), robot_(robot_point), camera_(camera_point), options_(options) {
  options_.validate("BoundaryGraspPlanner");
  require(robot_point.allFinite() && camera_point.allFinite(),
          "BoundaryGraspPlanner: the robot and camera points must be finite");
}

BoundaryGrasp BoundaryGraspPlanner::update(
    const std::vector<Eigen::Vector3d>& boundary,
    const std::function<bool(const BoundaryGrasp&)>& feasible) {
  const std::string who = "BoundaryGraspPlanner::update";
  require(boundary.size() >= 3, who, ": needs at least 3 boundary points (got ", boundary.size(),
          ")");
  for (std::size_t i = 0; i < boundary.size(); ++i)
    require(boundary[i].allFinite(), who, ": boundary point ", i, " is not finite");
  BoundaryGrasp g;
  g.hand = hand_;
  g.frames = ++frames_;
  const Eigen::Vector3d up = options_.up.normalized();

  // Clockwise as seen from the robot point: the Newell normal points away from it.
  std::vector<Eigen::Vector3d> p = boundary;
  const int N = static_cast<int>(p.size());
  Eigen::Vector3d newell = Eigen::Vector3d::Zero(), centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < N; ++i) {
    newell += p[i].cross(p[(i + 1) % N]);
    centroid += p[i];
  }
  centroid /= N;
  if (newell.dot(robot_ - centroid) > 0) std::reverse(p.begin(), p.end());
  g.boundary = p;
  std::vector<double> seg(N);
  double total = 0;
  for (int i = 0; i < N; ++i) total += seg[i] = (p[(i + 1) % N] - p[i]).norm();
  const double L = options_.segment_length_m;
  if (total <= L) {
    g.message = "the boundary (" + std::to_string(total) + " m) is not longer than the segment";
    return g;
  }

  // Eqs. 4.16–4.19 for every start n; l is the step count whose length is closest to L.
  const Eigen::Vector3d v_orient = hand_ == robot::Hand::Left ? up : Eigen::Vector3d(-up);
  std::vector<BoundarySegment> segments;
  for (int n = 0; n < N; ++n) {
    double acc = 0;
    int l = 0;
    while (l < N - 1 && acc + seg[(n + l) % N] < L) acc += seg[(n + l++) % N];
    if (l < N - 1 && std::abs(acc + seg[(n + l) % N] - L) < std::abs(acc - L))
      acc += seg[(n + l++) % N];
    if (l == 0) continue;
    const Eigen::Vector3d& a = p[n];
    const Eigen::Vector3d& b = p[(n + l) % N];
    const double chord = (a - b).norm();
    if (chord < 1e-9) continue;
    BoundarySegment s;
    s.first = n;
    s.last = (n + l) % N;
    s.length_m = acc;
    s.E_curv = acc / chord;
    s.E_dist = previous_
                   ? ((a - previous_->first).norm() + (b - previous_->second).norm()) / (2 * acc)
                   : 0.0;
    s.E_orient = (a - b).dot(v_orient) / chord;
    s.E = options_.alpha_curv * s.E_curv + options_.alpha_dist * s.E_dist +
          options_.alpha_orient * s.E_orient;
    segments.push_back(s);
  }
  if (segments.empty()) {
    g.message = "no boundary segment of the requested length";
    return g;
  }
  // Lowest E first (ties: the lower start index, as a single pass would pick).
  std::stable_sort(segments.begin(), segments.end(),
                   [](const BoundarySegment& x, const BoundarySegment& y) { return x.E < y.E; });
  // Eq. 4.18's reference for the next frame: the segment chosen (below), else the lowest-E one.
  previous_ = std::pair{p[segments.front().first], p[segments.front().last]};

  OrganizedCloud cloud(N, 1);
  for (int i = 0; i < N; ++i) cloud.xyz()[i] = p[i].cast<float>();
  vision::PlaneFitOptions po;
  po.inlier_threshold_m = options_.plane_inlier_m;
  po.iterations = options_.plane_iterations;
  po.score_samples = static_cast<std::size_t>(N);
  po.seed = options_.seed;
  const vision::PlaneFit fit = vision::fit_plane_ransac(cloud, po);
  if (!fit.found) {
    g.segment = segments.front();
    g.message = "no plane fits the boundary points";
    return g;
  }
  g.plane = fit.plane;
  Eigen::Vector3d a = fit.plane.normal.normalized();
  if (a.dot(camera_ - centroid) > 0) a = -a;  // away from the camera: into the garment
  const double lim = options_.max_approach_tilt_deg * kPi / 180;
  const double elev = std::asin(std::clamp(a.dot(up), -1.0, 1.0));
  if (std::abs(elev) > lim) {
    Eigen::Vector3d h = a - a.dot(up) * up;
    if (h.norm() < 1e-9) {  // a horizontal boundary: point away from the camera instead
      h = centroid - camera_;
      h -= h.dot(up) * up;
    }
    if (h.norm() < 1e-9) {
      g.segment = segments.front();
      g.message =
          "the boundary is horizontal and the camera straight above it: no approach direction";
      return g;
    }
    a = std::cos(lim) * h.normalized() + std::sin(lim) * (elev > 0 ? 1.0 : -1.0) * up;
    g.approach_limited = true;
  }
  g.approach = a;
  const Eigen::Vector3d n_pl = fit.plane.normal.normalized();
  // Without a feasibility test only the lowest-E segment is a candidate (the thesis's rule).
  const std::size_t candidates = feasible ? segments.size() : 1;
  for (std::size_t k = 0; k < candidates; ++k) {
    const BoundarySegment& s = segments[k];
    g.segment = s;
    const Eigen::Vector3d a_pt = p[s.first], b_pt = p[s.last];
    const Eigen::Vector3d a_star = a_pt - fit.plane.signed_distance(a_pt) * n_pl;
    const Eigen::Vector3d b_star = b_pt - fit.plane.signed_distance(b_pt) * n_pl;
    Eigen::Vector3d o = hand_ == robot::Hand::Left ? a_star - b_star : b_star - a_star;
    o -= o.dot(a) * a;
    if (o.norm() >= 1e-9) {
      g.orientation = o.normalized();
      g.pre_grasp_position = 0.5 * (a_pt + b_pt);
      g.position = g.pre_grasp_position + options_.grasp_distance_m * a;
      g.pre_grasp = robot::grasp_pose(g.pre_grasp_position, a, g.orientation);
      g.grasp = robot::grasp_pose(g.position, a, g.orientation);
      if (!feasible || feasible(g)) {
        g.found = true;
        previous_ = std::pair{a_pt, b_pt};
        return g;
      }
    } else if (!feasible) {
      g.message = "the segment runs along the approach vector";
      return g;
    }
    ++g.rejected;
  }
  g.segment = segments.front();
  g.message = "no feasible segment (" + std::to_string(g.rejected) + " rejected)";
  return g;
}

std::string to_json(const InitialGrasp& g) {
  nlohmann::json j;
  j["found"] = g.found;
  if (!g.message.empty()) j["message"] = g.message;
  j["mean"] = json_vec3(g.mean);
  j["v1"] = json_vec3(g.v1);
  j["v2"] = json_vec3(g.v2);
  j["lambda"] = {g.lambda1, g.lambda2};
  j["flipped"] = g.flipped;
  j["width_v1_end_m"] = g.width_v1_end;
  j["width_other_end_m"] = g.width_other_end;
  j["line_points"] = g.line_points;
  if (g.found) {
    j["hand"] = to_string(g.hand);
    j["position"] = json_vec3(g.position);
    j["approach"] = json_vec3(g.approach);
    j["orientation"] = json_vec3(g.orientation);
    j["pre_grasp"] = pose(g.pre_grasp);
    j["grasp"] = pose(g.grasp);
  }
  return j.dump();
}

std::string to_json(const BoundaryGrasp& g) {
  nlohmann::json j;
  j["found"] = g.found;
  if (!g.message.empty()) j["message"] = g.message;
  j["hand"] = to_string(g.hand);
  j["frames"] = g.frames;
  j["rejected_segments"] = g.rejected;
  if (g.segment.first >= 0)
    j["segment"] = {{"first", g.segment.first},       {"last", g.segment.last},
                    {"length_m", g.segment.length_m}, {"E", g.segment.E},
                    {"E_curv", g.segment.E_curv},     {"E_dist", g.segment.E_dist},
                    {"E_orient", g.segment.E_orient}};
  if (g.found) {
    j["plane"] = {{"normal", json_vec3(g.plane.normal)}, {"d", g.plane.d}};
    j["approach_limited"] = g.approach_limited;
    j["approach"] = json_vec3(g.approach);
    j["orientation"] = json_vec3(g.orientation);
    j["pre_grasp"] = pose(g.pre_grasp);
    j["grasp"] = pose(g.grasp);
  }
  return j.dump();
}

}  // namespace hemline::detect
