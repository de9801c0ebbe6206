#include "hemline/detect/held.hpp"

#include <Eigen/Eigenvalues>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "hemline/core/error.hpp"
#include "hemline/core/polyline.hpp"
#include "hemline/topology/skeleton_graph.hpp"
#include "hemline/vision/thinning.hpp"
#include "json_util.hpp"
#include "timing.hpp"

namespace hemline::detect {
namespace {

using detail::Clock;
using detail::ms_since;

// The nearest (smallest depth) pixel within `radius` of p; (−1, −1) if none has depth.
Eigen::Vector2i nearest(const DepthImage& d, const Eigen::Vector2i& p, int radius) {
  Eigen::Vector2i best(-1, -1);
  float z = std::numeric_limits<float>::infinity();
  for (int dv = -radius; dv <= radius; ++dv)
    for (int du = -radius; du <= radius; ++du) {
      const int u = p.x() + du, v = p.y() + dv;
      if (!d.contains(u, v) || !(d(u, v) < z)) continue;
      z = d(u, v);
      best = {u, v};
    }
  return best;
}

constexpr double kRadiusCost = 0.001;  // m per pixel and radius step (see cycle_depths)

}  // namespace

void HeldOptions::validate(const std::string& who) const {
  edges.validate(who);
  for (std::size_t i = 0; i < extra_edges.size(); ++i)
    extra_edges[i].validate(to_message(who, ": extra edge setting ", i));
  corners.validate(who.c_str());
  require(std::isfinite(expected_length_m) && expected_length_m >= 0, who,
          ": expected length must be >= 0");
  require(std::isfinite(length_tolerance) && length_tolerance > 0, who,
          ": length tolerance must be > 0");
  require(depth_radius >= -1, who, ": depth radius ", depth_radius, " must be >= 0 (or -1)");
  require(search_radius >= 0 && side_offset >= 1 && min_cycle_px >= 3 && fill_holes_px >= 0 &&
              close_gaps_px >= 0,
          who,
          ": search radius >= 0, side offset >= 1, min cycle length >= 3 px, fill holes >= 0, "
          "close gaps >= 0");
  require(std::isfinite(min_convex_ratio) && min_convex_ratio >= 0 && min_convex_ratio <= 1 &&
              std::isfinite(prefilter_min_ratio) && prefilter_min_ratio >= 0 &&
              prefilter_min_ratio <= 1,
          who, ": convexity ratios must lie in [0, 1]");
  require(std::isfinite(abcm_spacing_m) && abcm_spacing_m > 0, who, ": ABCM spacing must be > 0");
  require(std::isfinite(length_weight) && length_weight >= 0, who, ": length weight ",
          length_weight, " must be >= 0");
  require(std::isfinite(min_facing) && min_facing >= 0 && min_facing <= 1, who, ": min facing ",
          min_facing, " must lie in [0, 1]");
  require(std::isfinite(max_depth_m) && max_depth_m >= 0, who, ": max depth must be >= 0 (got ",
          max_depth_m, ")");
  if (roi) require(roi->u0 < roi->u1 && roi->v0 < roi->v1, who, ": empty region of interest");
}

const char* to_string(HeldStatus s) {
  switch (s) {
    case HeldStatus::Ok:
      return "ok";
    case HeldStatus::NoCycle:
      return "no_cycle";
    case HeldStatus::NoMatch:
      return "no_match";
  }
  return "?";
}

LoopShape loop_shape(const std::vector<Eigen::Vector3d>& loop, const Eigen::Vector3d& eye) {
  require(loop.size() >= 3, "loop_shape: a loop needs >= 3 points, got ", loop.size());
  require(eye.allFinite(), "loop_shape: the eye is not finite");
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < loop.size(); ++i) {
    require(loop[i].allFinite(), "loop_shape: point ", i, " is not finite");
    c += loop[i];
  }
  c /= static_cast<double>(loop.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : loop) C += (p - c) * (p - c).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d ev = es.eigenvalues();
  return {ev(2) > 0 ? std::sqrt(std::max(0.0, ev(1)) / ev(2)) : 0.0,
          std::abs(es.eigenvectors().col(0).dot((eye - c).normalized()))};
}

std::vector<float> cycle_depths(const DepthImage& d, const std::vector<Eigen::Vector2i>& px, int r0,
                                int r1) {
  require(r0 >= 0 && r1 >= r0 && r1 - r0 < 255, "cycle_depths: radii ", r0, " ... ", r1,
          " must satisfy 0 <= r0 <= r1 < r0 + 255");
  const std::size_t n = px.size();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const int K = r1 - r0 + 1;
  std::vector<float> z(n * static_cast<std::size_t>(K), nan);  // z[k K + j]: radius r0 + j
  for (std::size_t k = 0; k < n; ++k)
    for (int j = 0; j < K; ++j) {
      const Eigen::Vector2i s = nearest(d, px[k], r0 + j);
      if (s.x() >= 0) z[k * K + static_cast<std::size_t>(j)] = d(s.x(), s.y());
    }
  if (K == 1) return z;  // one radius: p* (z[k] is pixel k's)
  std::vector<float> out(n, nan);
  std::vector<std::size_t> at;  // pixels with a depth within r1
  for (std::size_t k = 0; k < n; ++k)
    if (std::isfinite(z[k * K + static_cast<std::size_t>(K - 1)])) at.push_back(k);
  const std::size_t m = at.size();
  if (m == 0) return out;
  const double inf = std::numeric_limits<double>::infinity();
  auto zs = [&](std::size_t i, int j) {  // the i-th pixel with depth, state j
    return static_cast<double>(z[at[i] * K + static_cast<std::size_t>(j)]);
  };
  std::vector<std::uint8_t> back(m * static_cast<std::size_t>(K));
  std::vector<double> cost(static_cast<std::size_t>(K)), next(static_cast<std::size_t>(K));
  std::vector<std::uint8_t> path(m), best_path;
  double best_total = inf;
  for (int s0 = 0; s0 < K; ++s0) {  // the first pixel's state fixed: the cycle closes on it
    if (!std::isfinite(zs(0, s0))) continue;
    for (int j = 0; j < K; ++j) cost[static_cast<std::size_t>(j)] = j == s0 ? j * kRadiusCost : inf;
    for (std::size_t i = 1; i < m; ++i) {
      for (int j = 0; j < K; ++j) {
        double b = inf;
        int arg = 0;
        if (std::isfinite(zs(i, j)))
          for (int q = 0; q < K; ++q) {
            const double c = cost[static_cast<std::size_t>(q)] + std::abs(zs(i - 1, q) - zs(i, j));
            if (c < b) b = c, arg = q;
          }
        next[static_cast<std::size_t>(j)] = b + j * kRadiusCost;
        back[i * K + static_cast<std::size_t>(j)] = static_cast<std::uint8_t>(arg);
      }
      std::swap(cost, next);
    }
    double total = inf;
    int last = 0;
    for (int j = 0; j < K; ++j) {
      const double c = cost[static_cast<std::size_t>(j)] + std::abs(zs(m - 1, j) - zs(0, s0));
      if (c < total) total = c, last = j;
    }
    if (!(total < best_total)) continue;
    best_total = total;
    path[m - 1] = static_cast<std::uint8_t>(last);
    for (std::size_t i = m - 1; i > 0; --i) path[i - 1] = back[i * K + path[i]];
    best_path = path;
  }
  for (std::size_t i = 0; i < m && !best_path.empty(); ++i)
    out[at[i]] = static_cast<float>(zs(i, best_path[i]));
  return out;
}

double convexity_ratio(const std::vector<Eigen::Vector2i>& c, const DepthImage& d, int radius,
                       int offset, bool closed) {
  const int n = static_cast<int>(c.size());
  if (n < 3) return 0.0;
  int good = 0, tested = 0;
  for (int i = 0; i < n; ++i) {
    const int a = closed ? (i - 2 + n) % n : std::max(0, i - 2);
    const int b = closed ? (i + 2) % n : std::min(n - 1, i + 2);
    const Eigen::Vector2d t = (c[b] - c[a]).cast<double>();
    if (t.norm() == 0) continue;
    ++tested;
    const Eigen::Vector2i s = nearest(d, c[i], radius);
    if (s.x() < 0) continue;
    const Eigen::Vector2d nrm = Eigen::Vector2d(-t.y(), t.x()).normalized() * offset;
    const float z = d(s.x(), s.y());
    bool ok = true;
    for (int side : {-1, 1}) {
      const int u = static_cast<int>(std::lround(c[i].x() + side * nrm.x()));
      const int v = static_cast<int>(std::lround(c[i].y() + side * nrm.y()));
      if (d.contains(u, v) && std::isfinite(d(u, v)) && !(z < d(u, v))) ok = false;
    }
    good += ok;
  }
  return tested > 0 ? static_cast<double>(good) / tested : 0.0;
}

namespace {

// One edge setting's pass: the edge map (the region of interest, the depth cut, the exclusion
// mask, gap closing, hole filling), its thinning, the skeleton graph with the convexity
// pre-test, and the graph's simple cycles.
struct EdgePass {
  BinaryImage edges, thinned;
  topology::SkeletonGraph graph;
  std::vector<int> kept;  ///< graph edges left by the pre-test (the search's edge k = kept[k])
  int prefiltered = 0;
  topology::CycleSearch search;
  double edges_ms = 0, thinning_ms = 0, graph_ms = 0, cycles_ms = 0;
};

EdgePass edge_pass(const DepthImage& depth, const Camera& camera, const HeldOptions& o,
                   const vision::DepthEdgeOptions& eo, const BinaryImage* exclude) {
  const Intrinsics& K = camera.intrinsics();
  EdgePass p;
  auto t = Clock::now();
  if (o.roi) {
    // Edges of the region of interest only: computed on a crop with a margin that covers the
    // median, normal and angle neighbourhoods (so the ROI's pixels equal a whole-image run),
    // by the camera whose principal point is shifted by the crop's offset.
    const int m = eo.median / 2 + eo.normal_range + eo.angle_range + 3;
    const int u0 = std::max(0, o.roi->u0 - m), v0 = std::max(0, o.roi->v0 - m);
    const int u1 = std::min(K.width, o.roi->u1 + m), v1 = std::min(K.height, o.roi->v1 + m);
    p.edges = BinaryImage(K.width, K.height, 0);
    if (u0 < u1 && v0 < v1) {
      DepthImage crop(u1 - u0, v1 - v0);
      for (int v = v0; v < v1; ++v)
        for (int u = u0; u < u1; ++u) crop(u - u0, v - v0) = depth(u, v);
      Intrinsics Kc = K;
      Kc.width = u1 - u0;
      Kc.height = v1 - v0;
      Kc.cx -= u0;
      Kc.cy -= v0;
      const BinaryImage e =
          vision::depth_normal_edges(crop, Camera(Kc, camera.X_world_camera()), eo);
      for (int v = v0; v < v1; ++v)
        for (int u = u0; u < u1; ++u) p.edges(u, v) = e(u - u0, v - v0);
    }
  } else {
    p.edges = vision::depth_normal_edges(depth, camera, eo);
  }
  // The region of interest: the box, and depth up to max_depth_m (cut after the edge detection,
  // so that the cut itself makes no edge).
  const float lim = o.max_depth_m > 0 ? static_cast<float>(o.max_depth_m)
                                      : std::numeric_limits<float>::infinity();
  const int W = depth.width(), H = depth.height();
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      if ((o.roi && (u < o.roi->u0 || u >= o.roi->u1 || v < o.roi->v0 || v >= o.roi->v1)) ||
          !(depth(u, v) <= lim) || (exclude && (*exclude)(u, v)))
        p.edges(u, v) = 0;
  if (o.close_gaps_px > 0) {
    cv::Mat m(H, W, CV_8U, p.edges.data());
    const int k = 2 * o.close_gaps_px + 1;
    cv::dilate(m, m, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(k, k)));
  }
  if (o.fill_holes_px > 0) {
    cv::Mat holes(H, W, CV_8U);
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) holes.at<std::uint8_t>(v, u) = p.edges(u, v) ? 0 : 1;
    cv::Mat labels, stats, centroids;
    const int n = cv::connectedComponentsWithStats(holes, labels, stats, centroids, 4, CV_32S);
    std::vector<std::uint8_t> fill(static_cast<std::size_t>(n), 0);
    for (int i = 1; i < n; ++i) {
      const int x = stats.at<int>(i, cv::CC_STAT_LEFT), y = stats.at<int>(i, cv::CC_STAT_TOP);
      const int w = stats.at<int>(i, cv::CC_STAT_WIDTH), h = stats.at<int>(i, cv::CC_STAT_HEIGHT);
      fill[static_cast<std::size_t>(i)] = stats.at<int>(i, cv::CC_STAT_AREA) < o.fill_holes_px &&
                                          x > 0 && y > 0 && x + w < W && y + h < H;
    }
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u)
        if (fill[static_cast<std::size_t>(labels.at<int>(v, u))]) p.edges(u, v) = 1;
  }
  p.edges_ms = ms_since(t);
  t = Clock::now();
  p.thinned = vision::zhang_suen_thinning(p.edges);
  p.thinning_ms = ms_since(t);
  t = Clock::now();
  p.graph = topology::skeleton_graph(p.thinned);
  // Long edges that fail the convexity test cannot be the rim: dropped before the search.
  for (int e = 0; e < static_cast<int>(p.graph.edges.size()); ++e) {
    const auto& path = p.graph.edges[e].path;
    if (static_cast<int>(path.size()) >= o.prefilter_min_edge_px &&
        convexity_ratio(path, depth, o.search_radius, o.side_offset,
                        p.graph.edges[e].a == p.graph.edges[e].b) < o.prefilter_min_ratio) {
      ++p.prefiltered;
      continue;
    }
    p.kept.push_back(e);
  }
  std::vector<topology::MultigraphEdge> me;
  for (int e : p.kept) me.push_back({p.graph.edges[e].a, p.graph.edges[e].b});
  p.graph_ms = ms_since(t);
  t = Clock::now();
  p.search = topology::simple_cycles(static_cast<int>(p.graph.vertices.size()), me, o.limits);
  p.cycles_ms = ms_since(t);
  return p;
}

}  // namespace

HeldDetection detect_held(const DepthImage& depth, const Camera& camera, const HeldOptions& o,
                          const BinaryImage* exclude) {
  const auto t0 = Clock::now();
  o.validate("detect_held");
  const Intrinsics& K = camera.intrinsics();
  require(depth.width() == K.width && depth.height() == K.height, "detect_held: depth is ",
          depth.width(), " x ", depth.height(), ", the camera ", K.width, " x ", K.height);
  require(!exclude || (exclude->width() == K.width && exclude->height() == K.height),
          "detect_held: the exclusion mask is ", exclude ? exclude->width() : 0, " x ",
          exclude ? exclude->height() : 0, ", the camera ", K.width, " x ", K.height);
  HeldDetection out;
  // Each edge setting's cycles are candidates; the selection runs over all of them.
  std::vector<EdgePass> passes;
  passes.push_back(edge_pass(depth, camera, o, o.edges, exclude));
  for (const auto& eo : o.extra_edges) passes.push_back(edge_pass(depth, camera, o, eo, exclude));
  for (const EdgePass& p : passes) {
    out.graph_vertices += static_cast<int>(p.graph.vertices.size());
    out.graph_edges += static_cast<int>(p.graph.edges.size());
    out.prefiltered_edges += p.prefiltered;
    out.cycles += p.search.cycles.size();
    out.search_complete = out.search_complete && p.search.complete;
    out.edges_ms += p.edges_ms;
    out.thinning_ms += p.thinning_ms;
    out.graph_ms += p.graph_ms;
    out.cycles_ms += p.cycles_ms;
  }
  auto t = Clock::now();
  t = Clock::now();
  const int depth_radius = o.depth_radius >= 0 ? o.depth_radius : o.search_radius;

  // The cycle in 3-D (camera frame): each pixel's nearest depth (within `radius`; beyond the
  // search radius chosen along the cycle, cycle_depths), median-filtered along the cycle
  // (±kHalf pixels), so that a cycle running along a depth jump does not zig-zag between the
  // near and the far surface (which would inflate its length).
  constexpr int kHalf = 4;
  auto cycle_points = [&](const std::vector<Eigen::Vector2i>& px, int radius) {
    const int n = static_cast<int>(px.size());
    const std::vector<float> z = cycle_depths(depth, px, std::min(o.search_radius, radius), radius);
    std::vector<Eigen::Vector3d> pts;
    std::vector<int> at;
    std::vector<float> win;
    for (int k = 0; k < n; ++k) {
      win.clear();
      for (int d = -kHalf; d <= kHalf; ++d) {
        const float v = z[static_cast<std::size_t>(((k + d) % n + n) % n)];
        if (std::isfinite(v)) win.push_back(v);
      }
      if (win.empty()) continue;
      std::nth_element(win.begin(), win.begin() + static_cast<std::ptrdiff_t>(win.size() / 2),
                       win.end());
      const Eigen::Vector2i& p = px[static_cast<std::size_t>(k)];
      pts.push_back(camera.unproject(p.x(), p.y(), win[win.size() / 2]));
      at.push_back(k);
    }
    return std::pair{pts, at};
  };
  const Eigen::Isometry3d X = camera.X_world_camera().isometry();  // camera → world
  double best_ratio = -1, best_score = -std::numeric_limits<double>::infinity();
  bool best_meets = false;
  int edge_on = 0;  // candidates of the expected length whose points face the camera too little
  for (std::size_t pass = 0; pass < passes.size(); ++pass)
    for (const auto& c : passes[pass].search.cycles) {
      std::vector<int> edges;
      for (int k : c) edges.push_back(passes[pass].kept[k]);
      const std::vector<Eigen::Vector2i> px = passes[pass].graph.cycle_pixels(edges);
      if (static_cast<int>(px.size()) < o.min_cycle_px) continue;
      const auto pts = cycle_points(px, o.search_radius).first;
      double len = 0;
      for (std::size_t k = 0; k + 4 < pts.size(); k += 4) len += (pts[k + 4] - pts[k]).norm();
      if (pts.size() >= 8) len += (pts.front() - pts[(pts.size() - 1) / 4 * 4]).norm();
      HeldDetection::Candidate& cand = out.candidates.emplace_back();
      cand.edge_setting = static_cast<int>(pass);
      cand.length_m = len;
      for (std::size_t k = 0; k < pts.size(); k += 4) cand.points.push_back(X * pts[k]);
      cand.length_ok =
          o.expected_length_m <= 0 || std::abs(len / o.expected_length_m - 1) <= o.length_tolerance;
      if (!cand.length_ok) continue;
      const double r = convexity_ratio(px, depth, o.search_radius, o.side_offset, true);
      cand.convex_ratio = r;
      // Facing of the cycle's points, one per pixel (the camera's own sampling: a stretch along a
      // depth jump, few pixels but long in 3-D, weighs little; docs/detect.md compares it with
      // the facing of the 1 cm points).
      if (pts.size() >= 3) cand.facing = loop_shape(pts, Eigen::Vector3d::Zero()).facing;
      if (cand.facing < o.min_facing) {
        ++edge_on;
        continue;
      }
      // The thesis: the best ratio (among cycles of the expected length); with a length weight,
      // cycles that reach the minimal ratio are ranked by ratio − weight · |length / expected − 1|
      // (and before every cycle below it).
      const bool meets = r >= o.min_convex_ratio;
      const double score = meets && o.length_weight > 0 && o.expected_length_m > 0
                               ? r - o.length_weight * std::abs(len / o.expected_length_m - 1)
                               : r;
      if (std::pair(meets, score) > std::pair(best_meets, best_score)) {
        best_meets = meets;
        best_score = score;
        best_ratio = r;
        out.cycle_px = px;
        out.convex_ratio = r;
        out.length_m = len;
        out.selected = static_cast<int>(out.candidates.size()) - 1;
        out.edge_setting = static_cast<int>(pass);
      }
    }
  out.select_ms = ms_since(t);
  // The pictures: the edge map and skeleton the selected cycle came from (else the first's).
  out.edges = std::move(passes[static_cast<std::size_t>(out.edge_setting)].edges);
  out.thinned = std::move(passes[static_cast<std::size_t>(out.edge_setting)].thinned);
  auto finish = [&](HeldStatus s, std::string msg) {
    out.status = s;
    out.message = std::move(msg);
    out.total_ms = ms_since(t0);
    return out;
  };
  if (out.cycles == 0)
    return finish(HeldStatus::NoCycle,
                  to_message("no cycle in the skeleton graph", passes.size() > 1 ? "s" : "", " (",
                             out.graph_edges, " edges, ", out.prefiltered_edges,
                             " dropped by the convexity pre-test)",
                             out.search_complete ? "" : "; the cycle search hit its limit"));
  if (best_ratio < o.min_convex_ratio)
    return finish(HeldStatus::NoMatch,
                  to_message(out.cycles, " cycles, none ",
                             o.expected_length_m > 0 ? "of the expected length " : "",
                             "with a convex ratio >= ", o.min_convex_ratio,
                             best_ratio >= 0 ? to_message(" (best ", best_ratio, ")") : "",
                             edge_on > 0 ? to_message("; ", edge_on, " facing the camera < ",
                                                      o.min_facing, " not considered")
                                         : ""));
  // 3-D: the corner polygon and the 1 cm points.
  std::vector<Eigen::Vector3d> chain;
  std::vector<Eigen::Vector2d> chain2;
  std::vector<double> chain_z;  // camera frame
  {
    const auto [pts, at] = cycle_points(out.cycle_px, depth_radius);
    for (std::size_t k = 0; k < pts.size(); ++k) {
      chain.push_back(X * pts[k]);
      chain2.push_back(out.cycle_px[static_cast<std::size_t>(at[k])].cast<double>());
      chain_z.push_back(pts[k].z());
    }
  }
  if (chain.size() >= 8) {
    const auto curve = vision::resample_closed(chain2, 2.0);
    std::vector<int> corners = vision::css_corners(curve, o.corners);
    if (corners.size() < 3) {
      corners.clear();
      for (int k = 0; k < 12; ++k) corners.push_back(static_cast<int>(curve.size() * k / 12));
    }
    // Each corner: its view ray ∩ the plane parallel to the image at the depth of the nearest
    // point of the chain (the nearest pixel's depth, median-filtered along the cycle).
    for (int c : corners) {
      std::size_t near = 0;
      for (std::size_t k = 1; k < chain2.size(); ++k)
        if ((chain2[k] - curve[c]).squaredNorm() < (chain2[near] - curve[c]).squaredNorm())
          near = k;
      out.boundary.push_back(X * camera.unproject(curve[c].x(), curve[c].y(), chain_z[near]));
    }
    out.abcm_points = resample_closed_polyline(std::span<const Eigen::Vector3d>(chain),
                                               o.abcm_spacing_m, 4, "detect_held");
  }
  return finish(HeldStatus::Ok, {});
}

double loop_disagreement_m(const std::vector<Eigen::Vector3d>& a,
                           const std::vector<Eigen::Vector3d>& b) {
  require(a.size() >= 2 && b.size() >= 2, "loop_disagreement_m: loops need >= 2 points, got ",
          a.size(), " and ", b.size());
  return std::max(mean_distance_to_closed_polyline(a, b), mean_distance_to_closed_polyline(b, a));
}

FrameConsensus frame_consensus(const std::vector<std::vector<Eigen::Vector3d>>& loops,
                               double tolerance_m) {
  require(!loops.empty(), "frame_consensus: no loops");
  require(std::isfinite(tolerance_m) && tolerance_m > 0, "frame_consensus: tolerance ", tolerance_m,
          " must be finite and > 0");
  const std::size_t n = loops.size();
  std::vector<int> support(n, 1);
  for (std::size_t j = 0; j < n; ++j)
    for (std::size_t i = 0; i < j; ++i)
      if (loop_disagreement_m(loops[i], loops[j]) <= tolerance_m) ++support[i], ++support[j];
  if (n == 1) require(loops[0].size() >= 2, "frame_consensus: loop 0 has < 2 points");
  FrameConsensus c;
  for (std::size_t j = 0; j < n; ++j)
    if (support[j] >= c.support) c = {static_cast<int>(j), support[j]};
  return c;
}

LookAnswer look_answer(const std::vector<std::vector<Eigen::Vector3d>>& loops, double tolerance_m,
                       int consensus_frames) {
  require(consensus_frames >= 1, "look_answer: consensus_frames ", consensus_frames,
          " must be >= 1");
  const FrameConsensus c = frame_consensus(loops, tolerance_m);
  LookAnswer a;
  a.index = c.support >= consensus_frames ? c.index : static_cast<int>(loops.size()) - 1;
  const auto& best = loops[static_cast<std::size_t>(a.index)];
  for (std::size_t i = 0; i < loops.size(); ++i)
    if (static_cast<int>(i) == a.index || loop_disagreement_m(loops[i], best) <= tolerance_m)
      a.agreeing.push_back(static_cast<int>(i));
  return a;
}

std::string to_json(const HeldDetection& h) {
  using nlohmann::json;
  json j{{"status", to_string(h.status)},
         {"message", h.message},
         {"graph",
          {{"vertices", h.graph_vertices},
           {"edges", h.graph_edges},
           {"prefiltered_edges", h.prefiltered_edges}}},
         {"cycles", h.cycles},
         {"search_complete", h.search_complete},
         {"convex_ratio", h.convex_ratio},
         {"length_m", h.length_m},
         {"timings_ms",
          {{"edges", h.edges_ms},
           {"thinning", h.thinning_ms},
           {"graph", h.graph_ms},
           {"cycles", h.cycles_ms},
           {"select", h.select_ms},
           {"total", h.total_ms}}}};
  json cyc = json::array(), bnd = json::array(), pts = json::array();
  for (const auto& p : h.cycle_px) cyc.push_back({p.x(), p.y()});
  for (const auto& p : h.boundary) bnd.push_back(detail::json_vec3(p));
  for (const auto& p : h.abcm_points) pts.push_back(detail::json_vec3(p));
  json cands = json::array();
  for (const auto& c : h.candidates)
    cands.push_back({{"edge_setting", c.edge_setting},
                     {"length_m", c.length_m},
                     {"convex_ratio", c.convex_ratio},
                     {"facing", c.facing},
                     {"length_ok", c.length_ok}});
  j["candidates"] = cands;
  j["selected"] = h.selected;
  j["edge_setting"] = h.edge_setting;
  j["cycle_px"] = cyc;
  j["boundary"] = bnd;
  j["abcm_points"] = pts;
  return j.dump(1);
}

}  // namespace hemline::detect
