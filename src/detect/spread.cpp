#include "hemline/detect/spread.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <opencv2/imgproc.hpp>

#include "hemline/core/error.hpp"
#include "hemline/core/polyline.hpp"
#include "json_util.hpp"
#include "timing.hpp"

namespace hemline::detect {

const char* to_string(EdgeHeight e) {
  return e == EdgeHeight::Table ? "table" : "measured";
}

EdgeHeight parse_edge_height(const std::string& name) {
  if (name == "table") return EdgeHeight::Table;
  if (name == "measured") return EdgeHeight::Measured;
  fail("edge height '", name, "' is unknown; allowed: table, measured");
}

namespace {

using detail::Clock;
using detail::ms_since;

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

Eigen::Vector2d area_centroid(const Polygon2& p) {
  Eigen::Vector2d c = Eigen::Vector2d::Zero();
  double a = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector2d& u = p[i];
    const Eigen::Vector2d& v = p[(i + 1) % p.size()];
    const double w = cross2(u, v);
    a += w;
    c += w * (u + v);
  }
  return c / (3 * a);
}

// Cumulative arc length at each vertex, perimeter 1.
std::vector<double> vertex_arcs(const Polygon2& p) {
  std::vector<double> s(p.size(), 0.0);
  for (std::size_t i = 1; i < p.size(); ++i) s[i] = s[i - 1] + (p[i] - p[i - 1]).norm();
  const double len = perimeter(p);
  for (auto& v : s) v /= len;
  return s;
}

// Normalised polygon: centroid at 0, perimeter 1, rotated by `angle`.
Polygon2 normalised(const Polygon2& p, double angle) {
  const Eigen::Vector2d c = area_centroid(p);
  const double len = perimeter(p);
  const Eigen::Rotation2Dd R(angle);
  Polygon2 out;
  for (const auto& v : p) out.push_back(R * ((v - c) / len));
  return out;
}

}  // namespace

void OpeningSearchOptions::validate(const std::string& who) const {
  for (double v :
       {outlying_threshold, inlying_threshold, alpha_arc, alpha_dist, alpha_orient, alpha_length})
    require(std::isfinite(v) && v >= 0, who,
            ": opening search thresholds and weights must be finite and >= 0");
}

Eigen::Vector2d overlay_point(const Polygon2& polygon, const GarmentTemplate& t,
                              const TurningMatch& m, const Eigen::Vector2d& p) {
  return area_centroid(polygon) +
         perimeter(polygon) / perimeter(t.polygon) *
             (Eigen::Rotation2Dd(-m.rotation) * (p - area_centroid(t.polygon)));
}

Polygon2 overlay_template(const Polygon2& polygon, const GarmentTemplate& t,
                          const TurningMatch& m) {
  Polygon2 out;
  for (const auto& v : t.polygon) out.push_back(overlay_point(polygon, t, m, v));
  return out;
}

std::vector<PolygonOpening> find_openings(const Polygon2& polygon, const GarmentTemplate& t,
                                          const TurningMatch& m, const OpeningSearchOptions& o) {
  require(polygon.size() >= 3, "find_openings: polygon needs >= 3 vertices");
  o.validate("find_openings");
  const int n = static_cast<int>(polygon.size());
  const int nt = static_cast<int>(t.polygon.size());
  const Polygon2 X = normalised(polygon, 0), T = normalised(t.polygon, -m.rotation);
  const std::vector<double> ax = vertex_arcs(polygon), at = vertex_arcs(t.polygon);
  auto d_arc = [&](int ti, int vj) {  // eq. 4.9, with v_R at arc u on the polygon
    const double d = std::abs(at[ti] - wrap_arc(ax[vj] - m.shift));
    return std::min(d, 1 - d);
  };
  // Approximately linear segments v_i → v_j (counterclockwise, 1 … n − 2 edges).
  struct Candidate {
    int i, j;
  };
  std::vector<Candidate> cand;
  for (int i = 0; i < n; ++i)
    for (int k = 1; k <= n - 2; ++k) {
      const int j = (i + k) % n;
      const Eigen::Vector2d d = X[j] - X[i];
      const double len = d.norm();
      if (len <= 0) continue;
      bool linear = true;
      for (int q = 1; q < k && linear; ++q) {
        const double side = cross2(d, X[(i + q) % n] - X[i]) / len;  // > 0: inside (left)
        linear = side >= 0 ? side <= o.inlying_threshold : -side <= o.outlying_threshold;
      }
      if (linear) cand.push_back({i, j});
    }
  // F (eqs. 4.10–4.14) for every opening and candidate.
  const std::size_t no = t.openings.size();
  std::vector<std::vector<PolygonOpening>> ranked(no);
  for (std::size_t k = 0; k < no; ++k) {
    const int ta = t.openings[k].from % nt, tb = t.openings[k].to % nt;
    const Eigen::Vector2d te = T[tb] - T[ta];
    for (const Candidate& c : cand) {
      PolygonOpening r;
      r.name = t.openings[k].name;
      r.from = c.i;
      r.to = c.j;
      const Eigen::Vector2d ve = X[c.j] - X[c.i];
      r.f_arc = d_arc(ta, c.i) + d_arc(tb, c.j);
      r.f_dist = (T[ta] - X[c.i]).norm() + (T[tb] - X[c.j]).norm();
      r.f_orient = std::acos(std::clamp(te.dot(ve) / (te.norm() * ve.norm()), -1.0, 1.0));
      r.f_length = std::abs(1 - ve.norm() / te.norm());
      r.cost = o.alpha_arc * r.f_arc + o.alpha_dist * r.f_dist + o.alpha_orient * r.f_orient +
               o.alpha_length * r.f_length;
      ranked[k].push_back(r);
    }
    std::sort(ranked[k].begin(), ranked[k].end(),
              [](const PolygonOpening& a, const PolygonOpening& b) { return a.cost < b.cost; });
  }
  // Greedy, cheapest opening first: each takes its best segment sharing no edge with those
  // already taken.
  std::vector<std::size_t> order(no);
  for (std::size_t k = 0; k < no; ++k) order[k] = k;
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    const double ca = ranked[a].empty() ? 1e300 : ranked[a][0].cost;
    const double cb = ranked[b].empty() ? 1e300 : ranked[b][0].cost;
    return ca < cb;
  });
  std::vector<std::uint8_t> used(n, 0);  // edge e = v_e → v_{e+1}
  std::vector<PolygonOpening> out(no);
  for (std::size_t k : order) {
    bool found = false;
    for (const PolygonOpening& r : ranked[k]) {
      bool free = true;
      for (int e = r.from; e != r.to && free; e = (e + 1) % n) free = !used[e];
      if (!free) continue;
      for (int e = r.from; e != r.to; e = (e + 1) % n) used[e] = 1;
      out[k] = r;
      found = true;
      break;
    }
    require(found, "find_openings: no free segment left for opening '", t.openings[k].name,
            "' (the polygon has fewer edges than the template has openings)");
  }
  return out;
}

Classification classify_polygon(const Polygon2& polygon,
                                const std::vector<GarmentTemplate>& templates) {
  require(!templates.empty(), "classify_polygon: no templates");
  const TurningFunction tx = turning_function(polygon);
  Classification c;
  for (std::size_t k = 0; k < templates.size(); ++k) {
    const TurningMatch m = match_turning(tx, turning_function(templates[k].polygon));
    c.scores.emplace_back(templates[k].category, m.distance);
    if (k == 0 || m.distance < c.match.distance) {
      c.match = m;
      c.best = k;
    }
  }
  return c;
}

const char* to_string(SpreadStatus s) {
  switch (s) {
    case SpreadStatus::Ok:
      return "ok";
    case SpreadStatus::NoTable:
      return "no_table";
    case SpreadStatus::NoGarment:
      return "no_garment";
    case SpreadStatus::SeveralGarments:
      return "several_garments";
    case SpreadStatus::CutByBorder:
      return "cut_by_border";
    case SpreadStatus::NoMatch:
      return "no_match";
    case SpreadStatus::BadOutline:
      return "bad_outline";
  }
  return "?";
}

void SpreadDetectorOptions::validate(const std::string& who) const {
  for (const auto& t : templates) t.validate(who);
  segmentation.validate(who);
  corners.validate(who.c_str());
  openings.validate(who);
  require(std::isfinite(contour_spacing_m) && contour_spacing_m > 0, who, ": contour spacing ",
          contour_spacing_m, " must be > 0");
  require(std::isfinite(max_match_distance) && max_match_distance > 0, who,
          ": max match distance must be > 0");
  require(min_garment_px >= 1, who, ": min garment pixels must be >= 1");
  require(std::isfinite(second_garment_fraction) && second_garment_fraction > 0 &&
              second_garment_fraction <= 1,
          who, ": second garment fraction must be in (0, 1]");
  require(std::isfinite(boundary_height_m) && boundary_height_m > 0 &&
              std::isfinite(abcm_spacing_m) && abcm_spacing_m > 0,
          who, ": boundary height and ABCM spacing must be > 0");
  if (table)
    require(table->normal.allFinite() && std::abs(table->normal.norm() - 1) < 1e-6 &&
                std::isfinite(table->d),
            who, ": the table plane needs a finite unit normal");
}

Eigen::Vector3d SpreadDetection::to_world(const Eigen::Vector2d& q, double height) const {
  return plane_origin + q.x() * plane_x + q.y() * plane_y + height * table.normal;
}

SpreadDetection detect_spread(const Frame& frame, const SpreadDetectorOptions& options) {
  const auto t0 = Clock::now();
  options.validate("detect_spread");
  const OrganizedCloud& cloud = frame.cloud;
  require(cloud.is_organized() && cloud.size() > 0,
          "detect_spread: the frame needs an organized "
          "cloud");
  const int W = cloud.width(), H = cloud.height();
  require(frame.camera.intrinsics().width == W && frame.camera.intrinsics().height == H,
          "detect_spread: the frame's camera (", frame.camera.intrinsics().width, " x ",
          frame.camera.intrinsics().height, ") does not match the cloud (", W, " x ", H, ")");
  const std::vector<GarmentTemplate> templates =
      options.templates.empty() ? thesis_templates() : options.templates;
  SpreadDetection out;
  const Eigen::Vector3d cam = frame.camera.X_world_camera().translation();
  auto finish = [&](SpreadStatus s, std::string msg) {
    out.status = s;
    out.message = std::move(msg);
    out.total_ms = ms_since(t0);
    return out;
  };

  // 1. Table plane, oriented towards the camera (the garment's side).
  if (options.table) {
    out.table = *options.table;
  } else {
    vision::PlaneFitOptions pf = options.plane_fit;
    pf.orient_towards = cam;
    const vision::PlaneFit fit = vision::fit_plane_ransac(cloud, pf);
    std::size_t valid = 0;
    for (const auto& p : cloud.xyz()) valid += p.allFinite();
    if (!fit.found || fit.inliers < valid / 5)
      return finish(SpreadStatus::NoTable,
                    to_message("no table plane: RANSAC found ", fit.found ? fit.inliers : 0,
                               " inliers of ", valid, " valid points (need 20 %)"));
    out.table = fit.plane;
  }
  if (out.table.signed_distance(cam) < 0) {
    out.table.normal = -out.table.normal;
    out.table.d = -out.table.d;
  }
  const Eigen::Vector3d& nrm = out.table.normal;
  out.plane_origin = -out.table.d * nrm;
  Eigen::Vector3d ex = Eigen::Vector3d::UnitX() - nrm.x() * nrm;
  if (ex.norm() < 0.1) ex = Eigen::Vector3d::UnitY() - nrm.y() * nrm;
  out.plane_x = ex.normalized();
  out.plane_y = nrm.cross(out.plane_x);

  // 2. Segmentation and the garment region.
  auto ts = Clock::now();
  out.segmentation = vision::segment_above_plane(frame, out.table, options.segmentation);
  cv::Mat mask(H, W, CV_8UC1, out.segmentation.mask.data());
  cv::Mat labels, stats, centroids;
  const int nl = cv::connectedComponentsWithStats(mask, labels, stats, centroids, 8, CV_32S);
  std::vector<std::pair<int, int>> regions;  // (area, label)
  for (int l = 1; l < nl; ++l) {
    const int area = stats.at<int>(l, cv::CC_STAT_AREA);
    if (area >= options.min_garment_px) regions.emplace_back(area, l);
  }
  std::sort(regions.rbegin(), regions.rend());
  out.segmentation_ms = ms_since(ts);
  if (regions.empty())
    return finish(SpreadStatus::NoGarment, to_message("no region above the table reaches ",
                                                      options.min_garment_px, " pixels"));
  if (regions.size() > 1 && regions[1].first >= options.second_garment_fraction * regions[0].first)
    return finish(SpreadStatus::SeveralGarments,
                  to_message(regions.size(), " regions above the table; the two largest have ",
                             regions[0].first, " and ", regions[1].first, " pixels"));
  const int g = regions[0].second;
  {
    const int x = stats.at<int>(g, cv::CC_STAT_LEFT), y = stats.at<int>(g, cv::CC_STAT_TOP);
    const int w = stats.at<int>(g, cv::CC_STAT_WIDTH), h = stats.at<int>(g, cv::CC_STAT_HEIGHT);
    if (x == 0 || y == 0 || x + w == W || y + h == H)
      return finish(SpreadStatus::CutByBorder,
                    to_message("the garment region (", w, " x ", h, " px at ", x, ", ", y,
                               ") touches the image border"));
  }

  // 3. Outline: pixels → view rays ∩ the plane parallel to the table at the height of the
  // garment's edge → plane frame; resampled; CSS corners.
  auto to = Clock::now();
  cv::Mat region = labels == g;
  out.edge_height_m = 0;
  if (options.edge_height == EdgeHeight::Measured) {
    // Median height of the garment's points in a ring 3–8 px inside its outline.
    cv::Mat inner, outer;
    cv::erode(region, outer, cv::Mat(), cv::Point(-1, -1), 3);
    cv::erode(region, inner, cv::Mat(), cv::Point(-1, -1), 8);
    std::vector<double> heights;
    for (int v = 0; v < H; ++v)
      for (int u = 0; u < W; ++u) {
        if (!outer.at<std::uint8_t>(v, u) || inner.at<std::uint8_t>(v, u)) continue;
        const Eigen::Vector3f& p = cloud.xyz()[static_cast<std::size_t>(v) * W + u];
        if (p.allFinite()) heights.push_back(out.table.signed_distance(p.cast<double>()));
      }
    if (!heights.empty()) {
      std::nth_element(heights.begin(), heights.begin() + heights.size() / 2, heights.end());
      out.edge_height_m = heights[heights.size() / 2];
    }
  }
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(region, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  std::size_t best = 0;
  for (std::size_t k = 1; k < contours.size(); ++k)
    if (contours[k].size() > contours[best].size()) best = k;
  const Intrinsics& K = frame.camera.intrinsics();
  const Eigen::Matrix3d R = frame.camera.X_world_camera().rotation();
  // OpenCV traces the centres of the region's boundary pixels; the region's edge lies half a
  // pixel further out (along the outward normal of the traced curve).
  const std::vector<cv::Point>& trace = contours.at(best);
  const int nt = static_cast<int>(trace.size());
  double area_px = 0;
  for (int i = 0; i < nt; ++i) {
    const cv::Point& a = trace[i];
    const cv::Point& b = trace[(i + 1) % nt];
    area_px += static_cast<double>(a.x) * b.y - static_cast<double>(b.x) * a.y;
  }
  const double side = area_px >= 0 ? 1.0 : -1.0;
  for (int i = 0; i < nt; ++i) {
    const cv::Point& a = trace[(i + nt - 2) % nt];
    const cv::Point& b = trace[(i + 2) % nt];
    Eigen::Vector2d tang(b.x - a.x, b.y - a.y);
    Eigen::Vector2d q(trace[i].x, trace[i].y);
    if (tang.norm() > 0) q += 0.5 * side * Eigen::Vector2d(tang.y(), -tang.x()).normalized();
    out.contour_px.push_back(q);
  }
  Polygon2 outline;
  for (const Eigen::Vector2d& p : out.contour_px) {
    const Eigen::Vector3d dir =
        R * Eigen::Vector3d((p.x() - K.cx) / K.fx, (p.y() - K.cy) / K.fy, 1);
    const double den = nrm.dot(dir);
    if (std::abs(den) < 1e-9) continue;
    const double t = -(out.table.signed_distance(cam) - out.edge_height_m) / den;
    if (!(t > 0)) continue;
    const Eigen::Vector3d q = cam + t * dir - out.plane_origin;
    outline.emplace_back(q.dot(out.plane_x), q.dot(out.plane_y));
  }
  if (outline.size() < 8)
    return finish(SpreadStatus::BadOutline, "the garment outline has fewer than 8 points");
  if (signed_area(outline) < 0) std::reverse(outline.begin(), outline.end());
  out.contour = vision::resample_closed(outline, options.contour_spacing_m);
  if (out.contour.size() < 8)
    return finish(SpreadStatus::BadOutline, "the garment outline is too short");
  out.polygon = vision::corner_polygon(out.contour, options.corners, options.refine_corners, 0.03);
  out.outline_ms = ms_since(to);
  if (out.polygon.size() < 3)
    return finish(SpreadStatus::BadOutline, to_message("the corner detector found ",
                                                       out.polygon.size(), " corners (need 3)"));

  // 4. Matching.
  auto tm = Clock::now();
  try {
    turning_function(out.polygon);
  } catch (const InvalidArgument& e) {
    return finish(SpreadStatus::BadOutline, e.what());
  }
  const Classification cls = classify_polygon(out.polygon, templates);
  out.scores = cls.scores;
  out.match = cls.match;
  const std::size_t bi = cls.best;
  out.matching_ms = ms_since(tm);
  if (out.match.distance > options.max_match_distance)
    return finish(SpreadStatus::NoMatch,
                  to_message("best template '", templates[bi].category, "' is at distance ",
                             out.match.distance, " > ", options.max_match_distance));

  // 5. Openings, boundary components, skeleton.
  auto tp = Clock::now();
  const GarmentTemplate& t = templates[bi];
  if (static_cast<int>(out.polygon.size()) < static_cast<int>(t.openings.size()) + 2)
    return finish(SpreadStatus::BadOutline,
                  to_message("the polygon has ", out.polygon.size(), " vertices, too few for the ",
                             t.openings.size(), " openings of '", t.category, "'"));
  const std::vector<PolygonOpening> found =
      find_openings(out.polygon, t, out.match, options.openings);
  const double h = options.boundary_height_m;
  for (const PolygonOpening& f : found) {
    SpreadOpening o;
    o.name = f.name;
    o.segment = f;
    o.a = out.to_world(out.polygon[f.from]);
    o.b = out.to_world(out.polygon[f.to]);
    o.rectangle = {o.a, o.b, o.b + h * nrm, o.a + h * nrm};
    o.abcm_points = resample_closed_polyline(std::span<const Eigen::Vector3d>(o.rectangle),
                                             options.abcm_spacing_m, 4, "detect_spread");
    out.openings.push_back(std::move(o));
  }
  // Skeleton (5.3.1): the centre keeps its place relative to the polygon centroid (template
  // offset scaled and rotated), the branches end at the centres of the detected openings.
  out.skeleton_center =
      out.to_world(overlay_point(out.polygon, t, out.match, t.skeleton_center), h / 2);
  for (const auto& o : out.openings) out.skeleton_ends.push_back(0.5 * (o.a + o.b) + h / 2 * nrm);
  out.category = t.category;
  out.openings_ms = ms_since(tp);
  return finish(SpreadStatus::Ok, {});
}

std::vector<SegmentError> segment_errors(const std::vector<NamedSegment>& detected,
                                         const std::vector<NamedSegment>& truth) {
  require(detected.size() <= 8 && truth.size() <= 8,
          "segment_errors: at most 8 segments per side (", detected.size(), ", ", truth.size(),
          " given)");
  auto error = [](const NamedSegment& d, const NamedSegment& t) {
    SegmentError e;
    e.detected = d.name;
    e.truth = t.name;
    e.position_m = (0.5 * (d.a + d.b) - 0.5 * (t.a + t.b)).norm();
    e.length_signed_m = (d.b - d.a).norm() - (t.b - t.a).norm();
    e.length_m = std::abs(e.length_signed_m);
    const Eigen::Vector3d u = (d.b - d.a).normalized(), v = (t.b - t.a).normalized();
    e.orientation_deg = std::acos(std::clamp(std::abs(u.dot(v)), 0.0, 1.0)) * 180 / M_PI;
    return e;
  };
  // Assign the smaller side into the larger: every injective map, by permutation.
  const bool swap = detected.size() > truth.size();
  const auto& small = swap ? truth : detected;
  const auto& large = swap ? detected : truth;
  std::vector<int> perm(large.size());
  for (std::size_t i = 0; i < perm.size(); ++i) perm[i] = static_cast<int>(i);
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> best_perm;
  do {
    double cost = 0;
    for (std::size_t i = 0; i < small.size(); ++i) {
      const NamedSegment& a = small[i];
      const NamedSegment& b = large[perm[i]];
      cost += (0.5 * (a.a + a.b) - 0.5 * (b.a + b.b)).norm();
    }
    if (cost < best) best = cost, best_perm = perm;
  } while (std::next_permutation(perm.begin(), perm.end()));
  std::vector<SegmentError> out;
  for (std::size_t i = 0; i < small.size(); ++i)
    out.push_back(swap ? error(large[best_perm[i]], small[i])
                       : error(small[i], large[best_perm[i]]));
  return out;
}

std::string to_json(const SpreadDetection& d) {
  using nlohmann::json;
  const auto v3 = detail::json_vec3;
  json j;
  j["status"] = to_string(d.status);
  if (!d.message.empty()) j["message"] = d.message;
  j["category"] = d.category;
  json scores = json::object();
  for (const auto& [name, m] : d.scores) scores[name] = m;
  j["scores"] = scores;
  j["match"] = {{"distance", d.match.distance},
                {"shift_u", d.match.shift},
                {"rotation_phi_rad", d.match.rotation}};
  j["table"] = {{"normal", v3(d.table.normal)}, {"d", d.table.d}};
  j["edge_height_m"] = d.edge_height_m;
  j["plane_frame"] = {{"origin", v3(d.plane_origin)}, {"x", v3(d.plane_x)}, {"y", v3(d.plane_y)}};
  json poly = json::array();
  for (const auto& p : d.polygon) poly.push_back(json::array({p.x(), p.y()}));
  j["polygon_plane_m"] = poly;
  json polyw = json::array();
  for (const auto& p : d.polygon) polyw.push_back(v3(d.to_world(p)));
  j["polygon_world"] = polyw;
  json ops = json::array();
  for (const auto& o : d.openings) {
    json pts = json::array(), rect = json::array();
    for (const auto& p : o.abcm_points) pts.push_back(v3(p));
    for (const auto& p : o.rectangle) rect.push_back(v3(p));
    ops.push_back({{"name", o.name},
                   {"a", v3(o.a)},
                   {"b", v3(o.b)},
                   {"length_m", (o.b - o.a).norm()},
                   {"rectangle", rect},
                   {"abcm_points", pts},
                   {"polygon_vertices", json::array({o.segment.from, o.segment.to})},
                   {"cost",
                    {{"F", o.segment.cost},
                     {"arc", o.segment.f_arc},
                     {"dist", o.segment.f_dist},
                     {"orient", o.segment.f_orient},
                     {"length", o.segment.f_length}}}});
  }
  j["openings"] = ops;
  json ends = json::array();
  for (const auto& e : d.skeleton_ends) ends.push_back(v3(e));
  j["skeleton"] = {{"center", v3(d.skeleton_center)}, {"ends", ends}};
  j["timings_ms"] = {{"segmentation", d.segmentation_ms},
                     {"outline", d.outline_ms},
                     {"matching", d.matching_ms},
                     {"openings", d.openings_ms},
                     {"total", d.total_ms}};
  return j.dump(1);
}

}  // namespace hemline::detect
