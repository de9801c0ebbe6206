#include "hemline/head/fit.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <numeric>
#include <sstream>

#include "hemline/core/error.hpp"

namespace hemline::head {

namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

double ms_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

template <class... A>
std::string str(const A&... a) {
  std::ostringstream o;
  (o << ... << a);
  return o.str();
}

// The q-quantile (linear interpolation) of `v` (reordered); NaN when empty.
double quantile(std::vector<double>& v, double q) {
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  const double x = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(std::floor(x));
  const std::size_t j = std::min(i + 1, v.size() - 1);
  return v[i] + (x - static_cast<double>(i)) * (v[j] - v[i]);
}

Vec3 horizontal(double yaw) {
  return {std::cos(yaw), std::sin(yaw), 0.0};
}

struct Extent {
  Vec3 centroid = Vec3::Zero();
  double zmin = kInf, zmax = -kInf, radius = 0;  // radius: horizontal, about the centroid
};
Extent extent(std::span<const Vec3> pts) {
  Extent e;
  for (const auto& p : pts) {
    e.centroid += p;
    e.zmin = std::min(e.zmin, p.z());
    e.zmax = std::max(e.zmax, p.z());
  }
  e.centroid /= static_cast<double>(pts.size());
  for (const auto& p : pts)
    e.radius = std::max(e.radius, std::hypot(p.x() - e.centroid.x(), p.y() - e.centroid.y()));
  return e;
}

// The range image of step 2 for the viewing direction d.
struct RangeImage {
  int cols = 0, rows = 0;
  double s0 = 0, z1 = 0, h = 0;  // column 0 at s = s0, row 0 at z = z1 (top)
  std::vector<float> r;          // NaN = empty
  std::vector<int> point;        // index of the cell's point, −1 = empty
  // Workspace of range_image (kept to reuse its memory).
  std::vector<std::int32_t> cell;
  std::vector<float> rr, sum;
  std::vector<int> count;
  float at(int row, int col) const { return r[static_cast<std::size_t>(row) * cols + col]; }
};

// Column c lies at s = (c − centre)·h, so that s = 0 is a column's centre and mirror axes at
// multiples of h/2 pair cells exactly. A cell's value is the mean r of its points within 1 cm of
// the cell's largest r (the surface nearest the viewer, averaged against the sensor's noise).
void range_image(std::span<const Vec3> pts, const Vec3& m, const Vec3& d, double radius,
                 double zmin, double zmax, double h, RangeImage& img) {
  img.h = h;
  const int centre = static_cast<int>(std::ceil(radius / h));
  img.s0 = -centre * h;
  img.z1 = zmax;
  img.cols = 2 * centre + 1;
  img.rows = static_cast<int>(std::ceil((zmax - zmin) / h)) + 1;
  const std::size_t n = static_cast<std::size_t>(img.cols) * img.rows;
  img.r.assign(n, -std::numeric_limits<float>::infinity());
  img.point.assign(n, -1);
  img.cell.resize(pts.size());
  img.rr.resize(pts.size());
  img.sum.assign(n, 0.0F);
  img.count.assign(n, 0);
  const double ux = d.y(), uy = -d.x();  // u = d × z
  const double inv = 1 / h;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const double qx = pts[i].x() - m.x(), qy = pts[i].y() - m.y();
    const int c = static_cast<int>(std::lround((qx * ux + qy * uy - img.s0) * inv));
    const int row = static_cast<int>(std::lround((img.z1 - pts[i].z()) * inv));
    if (c < 0 || c >= img.cols || row < 0 || row >= img.rows) {
      img.cell[i] = -1;
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(row) * img.cols + c;
    img.cell[i] = static_cast<std::int32_t>(k);
    img.rr[i] = static_cast<float>(qx * d.x() + qy * d.y());
    if (img.rr[i] > img.r[k]) {
      img.r[k] = img.rr[i];
      img.point[k] = static_cast<int>(i);
    }
  }
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (img.cell[i] < 0) continue;
    const auto k = static_cast<std::size_t>(img.cell[i]);
    if (img.rr[i] < img.r[k] - 0.01F) continue;
    img.sum[k] += img.rr[i];
    ++img.count[k];
  }
  for (std::size_t k = 0; k < n; ++k)
    img.r[k] = img.count[k] > 0 ? img.sum[k] / static_cast<float>(img.count[k]) : std::nanf("");
}

RangeImage range_image(std::span<const Vec3> pts, const Vec3& m, const Vec3& d, double radius,
                       double zmin, double zmax, double h) {
  RangeImage img;
  range_image(pts, m, d, radius, zmin, zmax, h, img);
  return img;
}

int centre_column(const RangeImage& img) {
  return static_cast<int>(std::lround(-img.s0 / img.h));
}

// Step 2's measure for the mirror axis at half-column `two_a` / 2 (kInf when undefined).
double symmetry_measure(const RangeImage& img, int two_a, int band, double min_overlap) {
  double sum = 0;
  int pairs = 0, cells = 0;
  const int a0 = (two_a + 1) / 2, b0 = two_a - a0;  // pair j: columns a0 − j and b0 + j
  for (int row = 0; row < img.rows; ++row) {
    const float* r = img.r.data() + static_cast<std::size_t>(row) * img.cols;
    for (int j = 1; j <= band; ++j) {
      const int cl = a0 - j, cr = b0 + j;
      const bool vl = cl >= 0 && cl < img.cols && !std::isnan(r[cl]);
      const bool vr = cr >= 0 && cr < img.cols && !std::isnan(r[cr]);
      cells += static_cast<int>(vl) + static_cast<int>(vr);
      if (vl && vr) {
        sum += std::abs(r[cl] - r[cr]);
        ++pairs;
      }
    }
  }
  if (pairs == 0 || pairs < min_overlap * cells / 2.0) return kInf;
  return sum / pairs;
}

// The image minus its normalised Gaussian blur (σ in cells; empty cells neither count nor get a
// value): the detail layer on which the nose is matched.
std::vector<float> detail(const std::vector<float>& img, int cols, int rows, double sigma) {
  const int R = std::max(1, static_cast<int>(std::ceil(3 * sigma)));
  std::vector<double> k(static_cast<std::size_t>(2 * R + 1));
  for (int i = -R; i <= R; ++i)
    k[static_cast<std::size_t>(i + R)] = std::exp(-i * i / (2 * sigma * sigma));
  const std::size_t n = img.size();
  std::vector<double> v(n), w(n), tv(n), tw(n);
  for (std::size_t i = 0; i < n; ++i) {
    const bool ok = !std::isnan(img[i]);
    v[i] = ok ? img[i] : 0.0;
    w[i] = ok ? 1.0 : 0.0;
  }
  auto pass = [&](const std::vector<double>& in, std::vector<double>& out, bool horizontal_pass) {
    for (int r = 0; r < rows; ++r)
      for (int c = 0; c < cols; ++c) {
        double s = 0;
        for (int i = -R; i <= R; ++i) {
          const int rr = horizontal_pass ? r : r + i, cc = horizontal_pass ? c + i : c;
          if (rr < 0 || rr >= rows || cc < 0 || cc >= cols) continue;
          s += k[static_cast<std::size_t>(i + R)] * in[static_cast<std::size_t>(rr) * cols + cc];
        }
        out[static_cast<std::size_t>(r) * cols + c] = s;
      }
  };
  pass(v, tv, true);
  pass(tv, v, false);
  pass(w, tw, true);
  pass(tw, w, false);
  std::vector<float> out(n, std::nanf(""));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isnan(img[i]) && w[i] > 0) out[i] = static_cast<float>(img[i] - v[i] / w[i]);
  return out;
}

struct Template {
  int half = 0;
  std::vector<double> t;  // (2 half + 1)², row-major, y = row offset (negative = up)
};

// The nose model's detail layer over ±window (the model drawn on a grid wide enough that the blur
// sees all of it, then cropped).
Template nose_template(const HeadFitOptions& o) {
  Template T;
  T.half = std::max(1, static_cast<int>(std::lround(o.nose_window_m / o.pixel_m)));
  const double sigma = o.detail_sigma_m / o.pixel_m;
  const int big = T.half + static_cast<int>(std::ceil(3 * sigma));
  const int nb = 2 * big + 1;
  std::vector<float> model(static_cast<std::size_t>(nb) * nb);
  for (int dy = -big; dy <= big; ++dy)
    for (int dx = -big; dx <= big; ++dx) {
      const double x = dx * o.pixel_m, y = -dy * o.pixel_m;  // y up
      const double sy = y >= 0 ? o.nose_up_m : o.nose_down_m;
      model[static_cast<std::size_t>(dy + big) * nb + dx + big] = static_cast<float>(
          std::exp(-x * x / (2 * o.nose_sigma_x_m * o.nose_sigma_x_m) - y * y / (2 * sy * sy)));
    }
  const std::vector<float> d = detail(model, nb, nb, sigma);
  const int n = 2 * T.half + 1;
  T.t.resize(static_cast<std::size_t>(n) * n);
  for (int dy = -T.half; dy <= T.half; ++dy)
    for (int dx = -T.half; dx <= T.half; ++dx)
      T.t[static_cast<std::size_t>(dy + T.half) * n + dx + T.half] =
          d[static_cast<std::size_t>(dy + big) * nb + dx + big];
  return T;
}

// NCC of the template centred at (row, col) over the cells holding a point (NaN if < 80 %).
double ncc_at(const RangeImage& img, const Template& T, int row, int col) {
  const int n = 2 * T.half + 1;
  double st = 0, si = 0, stt = 0, sii = 0, sti = 0;
  int cnt = 0;
  for (int dy = -T.half; dy <= T.half; ++dy) {
    const int rr = row + dy;
    if (rr < 0 || rr >= img.rows) continue;
    for (int dx = -T.half; dx <= T.half; ++dx) {
      const int cc = col + dx;
      if (cc < 0 || cc >= img.cols) continue;
      const float v = img.at(rr, cc);
      if (std::isnan(v)) continue;
      const double t = T.t[static_cast<std::size_t>(dy + T.half) * n + dx + T.half];
      st += t;
      si += v;
      stt += t * t;
      sii += static_cast<double>(v) * v;
      sti += t * v;
      ++cnt;
    }
  }
  if (cnt < 0.8 * n * n) return kNaN;
  const double vt = stt - st * st / cnt, vi = sii - si * si / cnt;
  if (vt <= 0 || vi <= 1e-18) return kNaN;
  return (sti - st * si / cnt) / std::sqrt(vt * vi);
}

// Golden-section minimum of f on [lo, hi].
template <class F>
double golden(F f, double lo, double hi, int iterations) {
  const double g = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = f(x1), f2 = f(x2);
  for (int i = 0; i < iterations; ++i) {
    if (f1 < f2) {
      hi = x2;
      x2 = x1;
      f2 = f1;
      x1 = hi - g * (hi - lo);
      f1 = f(x1);
    } else {
      lo = x1;
      x1 = x2;
      f1 = f2;
      x2 = lo + g * (hi - lo);
      f2 = f(x2);
    }
  }
  return 0.5 * (lo + hi);
}

Mat3 frame_of(double yaw, double alpha) {
  const Vec3 d = horizontal(yaw), z = Vec3::UnitZ();
  const Vec3 u = d.cross(z);
  Mat3 R;
  R.col(0) = u;
  R.col(1) = d * std::cos(alpha) + z * std::sin(alpha);
  R.col(2) = z * std::cos(alpha) - d * std::sin(alpha);
  return R;
}

// Mean squared distance of the face-window points from the cylinder at (α, ρ).
struct CylinderFit {
  double alpha = 0, shift = 0, msd = kInf;
};

CylinderFit fit_cylinder(std::span<const Vec3> face, const Vec3& nose, double yaw, double radius,
                         double alpha) {
  const Mat3 R = frame_of(yaw, alpha);
  // Coordinates in the plane ⟂ w(α): along v(α) and u.
  std::vector<Eigen::Vector2d> q;
  q.reserve(face.size());
  for (const auto& p : face) {
    const Vec3 x = p - nose;
    q.emplace_back(x.dot(R.col(1)), x.dot(R.col(0)));
  }
  auto msd = [&](double rho) {
    double s = 0;
    for (const auto& e : q) {
      const double x = e.x() + rho;
      const double dist = std::sqrt(x * x + e.y() * e.y()) - radius;
      s += dist * dist;
    }
    return s / static_cast<double>(q.size());
  };
  CylinderFit c;
  c.alpha = alpha;
  c.shift = golden(msd, 0.5 * radius, 2.0 * radius, 30);
  c.msd = msd(c.shift);
  return c;
}

double loss(double d, const HeadFitOptions& o) {
  if (o.loss == HeadLoss::Squared || std::abs(d) <= o.huber_m) return d * d;
  return 2 * o.huber_m * std::abs(d) - o.huber_m * o.huber_m;
}

double mean_loss(std::span<const Vec3> pts, const Ellipsoid& e, const HeadFitOptions& o) {
  double s = 0;
  const Vec3 half(e.a, e.b, e.c);
  for (const auto& p : pts) s += loss(closest_point_local(half, to_local(e, p)).distance, o);
  return s / static_cast<double>(pts.size());
}

// Step 6's ellipsoid from x = (a, γ', C_v, C_w).
// Step 6's ellipsoid from x = (a, γ', C_v, C_w[, b = c]).
Ellipsoid thesis_ellipsoid(const Ellipsoid& e0, const Vec3& nose, const Eigen::VectorXd& x) {
  const Eigen::AngleAxisd turn(x[1], e0.w());
  Ellipsoid e = e0;
  e.axes = turn.toRotationMatrix() * e0.axes;
  e.center = nose + turn * (e0.center - nose) + x[2] * e.v() + x[3] * e.w();
  e.a = x[0];
  if (x.size() > 4) e.b = e.c = x[4];
  return e;
}

// Step 7's ellipsoid from x = (ΔC (3), rotation vector (3), a, b, c).
Ellipsoid full_ellipsoid(const Ellipsoid& e0, const Eigen::VectorXd& x) {
  Ellipsoid e = e0;
  e.center = e0.center + x.head<3>();
  const Vec3 rv = x.segment<3>(3);
  const double angle = rv.norm();
  if (angle > 0) e.axes = Eigen::AngleAxisd(angle, rv / angle).toRotationMatrix() * e0.axes;
  e.a = x[6];
  e.b = x[7];
  e.c = x[8];
  return e;
}

std::vector<Vec3> thinned(std::span<const Vec3> pts, int max_points) {
  if (static_cast<int>(pts.size()) <= max_points) return {pts.begin(), pts.end()};
  std::vector<Vec3> out;
  out.reserve(static_cast<std::size_t>(max_points));
  for (int k = 0; k < max_points; ++k)
    out.push_back(
        pts[static_cast<std::size_t>(k) * pts.size() / static_cast<std::size_t>(max_points)]);
  return out;
}

HeadFit refuse(HeadFit f, HeadFitStatus s, std::string reason) {
  f.status = s;
  f.reason = std::move(reason);
  return f;
}

bool plausible(const Ellipsoid& e, const HeadFitOptions& o, std::string& why, const char* which) {
  if (e.a >= o.min_a_m && e.a <= o.max_a_m && e.b >= o.min_b_m && e.b <= o.max_b_m) return true;
  why = str("the ", which, " ellipsoid's a = ", e.a, " m, b = c = ", e.b, " m lie outside [",
            o.min_a_m, ", ", o.max_a_m, "] / [", o.min_b_m, ", ", o.max_b_m, "] m");
  return false;
}

}  // namespace

std::string_view to_string(HeadFitStatus s) {
  switch (s) {
    case HeadFitStatus::Ok:
      return "ok";
    case HeadFitStatus::TooFewPoints:
      return "too_few_points";
    case HeadFitStatus::SeveralBlobs:
      return "several_blobs";
    case HeadFitStatus::ViewFromBelow:
      return "view_from_below";
    case HeadFitStatus::NoSymmetry:
      return "no_symmetry";
    case HeadFitStatus::NoFace:
      return "no_face";
    case HeadFitStatus::ImplausibleSize:
      return "implausible_size";
  }
  return "?";
}

std::string_view to_string(HeadLoss l) {
  return l == HeadLoss::Squared ? "squared" : "huber";
}

HeadLoss parse_head_loss(std::string_view name) {
  if (name == "squared") return HeadLoss::Squared;
  if (name == "huber") return HeadLoss::Huber;
  fail("parse_head_loss: unknown loss '", name, "'; allowed: squared, huber");
}

void HeadFitOptions::validate() const {
  const char* w = "HeadFitOptions";
  auto positive = [&](const char* name, double v) {
    require(std::isfinite(v) && v > 0, w, ": ", name, " = ", v, " must be finite and > 0");
  };
  require(min_points >= 10, w, ": min_points = ", min_points, " must be >= 10");
  require(max_image_points >= 10, w, ": max_image_points = ", max_image_points, " must be >= 10");
  require(refine_step_deg >= 0 && std::isfinite(refine_step_deg), w,
          ": refine_step_deg = ", refine_step_deg, " must be finite and >= 0");
  require(max_second_fraction >= 0 && max_second_fraction <= 1, w,
          ": max_second_fraction = ", max_second_fraction, " must lie in [0, 1]");
  require(yaw_range_deg >= 0 && yaw_range_deg <= 180, w, ": yaw_range_deg = ", yaw_range_deg,
          " must lie in [0, 180]");
  for (const auto& [n, v] : {std::pair{"yaw_step_deg", yaw_step_deg},
                             {"pixel_m", pixel_m},
                             {"band_m", band_m},
                             {"nose_sigma_x_m", nose_sigma_x_m},
                             {"nose_up_m", nose_up_m},
                             {"nose_down_m", nose_down_m},
                             {"nose_window_m", nose_window_m},
                             {"region_link_m", region_link_m},
                             {"detail_sigma_m", detail_sigma_m},
                             {"cylinder_radius_m", cylinder_radius_m},
                             {"alpha_step_deg", alpha_step_deg},
                             {"sigma0", sigma0},
                             {"huber_m", huber_m},
                             {"min_a_m", min_a_m},
                             {"min_b_m", min_b_m}})
    positive(n, v);
  require(max_shift_m >= 0 && std::isfinite(max_shift_m), w, ": max_shift_m = ", max_shift_m,
          " must be finite and >= 0");
  require(min_overlap > 0 && min_overlap <= 1, w, ": min_overlap = ", min_overlap,
          " must lie in (0, 1]");
  require(candidates >= 1, w, ": candidates = ", candidates, " must be >= 1");
  require(min_ncc >= -1 && min_ncc <= 1, w, ": min_ncc = ", min_ncc, " must lie in [-1, 1]");
  require(alpha_range_deg >= 0 && alpha_range_deg < 90, w, ": alpha_range_deg = ", alpha_range_deg,
          " must lie in [0, 90)");
  require(percentile > 0.5 && percentile <= 1, w, ": percentile = ", percentile,
          " must lie in (0.5, 1]");
  require(generations >= 0, w, ": generations = ", generations, " must be >= 0");
  require(full_generations >= 0, w, ": full_generations = ", full_generations, " must be >= 0");
  require(population >= 2, w, ": population = ", population, " must be >= 2");
  require(max_points >= 10, w, ": max_points = ", max_points, " must be >= 10");
  require(max_a_m > min_a_m && std::isfinite(max_a_m), w, ": max_a_m = ", max_a_m,
          " must be finite and > min_a_m");
  require(max_b_m > min_b_m && std::isfinite(max_b_m), w, ": max_b_m = ", max_b_m,
          " must be finite and > min_b_m");
}

HeadRegion head_region(const OrganizedCloud& cloud, const Eigen::AlignedBox3d& box, double link_m) {
  require(cloud.is_organized(), "head_region: the cloud must be organized (width x height)");
  require(!box.isEmpty() && box.min().allFinite() && box.max().allFinite(),
          "head_region: the box is empty or not finite");
  require(std::isfinite(link_m) && link_m > 0, "head_region: link_m = ", link_m,
          " must be finite and > 0");
  const int W = cloud.width(), H = cloud.height();
  const auto n = static_cast<int>(cloud.size());
  std::vector<int> parent(static_cast<std::size_t>(n), -1);  // −1: not in the box
  HeadRegion out;
  for (int i = 0; i < n; ++i) {
    if (!cloud.is_valid(static_cast<std::size_t>(i))) continue;
    if (!box.contains(cloud.xyz()[static_cast<std::size_t>(i)].cast<double>())) continue;
    parent[static_cast<std::size_t>(i)] = i;
    ++out.in_box;
  }
  auto find = [&](int i) {
    while (parent[static_cast<std::size_t>(i)] != i) {
      auto& p = parent[static_cast<std::size_t>(i)];
      p = parent[static_cast<std::size_t>(p)];
      i = p;
    }
    return i;
  };
  const float link2 = static_cast<float>(link_m * link_m);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const int i = v * W + u;
      if (parent[static_cast<std::size_t>(i)] < 0) continue;
      for (const auto& [du, dv] : {std::pair{1, 0}, {-1, 1}, {0, 1}, {1, 1}}) {
        const int uu = u + du, vv = v + dv;
        if (uu < 0 || uu >= W || vv >= H) continue;
        const int j = vv * W + uu;
        if (parent[static_cast<std::size_t>(j)] < 0) continue;
        if ((cloud.xyz()[static_cast<std::size_t>(i)] - cloud.xyz()[static_cast<std::size_t>(j)])
                .squaredNorm() > link2)
          continue;
        const int a = find(i), b = find(j);
        if (a != b) parent[static_cast<std::size_t>(std::max(a, b))] = std::min(a, b);
      }
    }
  std::vector<int> size(static_cast<std::size_t>(n), 0);
  for (int i = 0; i < n; ++i)
    if (parent[static_cast<std::size_t>(i)] >= 0) ++size[static_cast<std::size_t>(find(i))];
  int best = -1;
  for (int i = 0; i < n; ++i) {
    if (size[static_cast<std::size_t>(i)] == 0) continue;
    ++out.regions;
    if (best < 0 || size[static_cast<std::size_t>(i)] > size[static_cast<std::size_t>(best)])
      best = i;
  }
  for (int i = 0; i < n; ++i)
    if (size[static_cast<std::size_t>(i)] > 0 && i != best)
      out.second = std::max(out.second, size[static_cast<std::size_t>(i)]);
  if (best < 0) return out;
  for (int i = 0; i < n; ++i)
    if (parent[static_cast<std::size_t>(i)] >= 0 && find(i) == best) {
      out.pixels.push_back(i);
      out.points.push_back(cloud.xyz()[static_cast<std::size_t>(i)].cast<double>());
    }
  return out;
}

std::vector<Vec3> upper_points(std::span<const Vec3> points, const Ellipsoid& e) {
  std::vector<Vec3> out;
  for (const auto& p : points)
    if ((p - e.center).dot(e.w()) > 0) out.push_back(p);
  return out;
}

double rmsd(std::span<const Vec3> points, const Ellipsoid& e) {
  if (points.empty()) return kNaN;
  HeadFitOptions squared;
  return std::sqrt(mean_loss(points, e, squared));
}

namespace {

// Runs Active-CMA-ES on f from y0 (bounds in the same units) for `generations`; the best point,
// √(best value so far) after each generation (first: y0's).
struct Run {
  Eigen::VectorXd best;
  std::vector<double> rmsd;
  policy::StopReason stop = policy::StopReason::None;
};
Run run_cmaes(const std::function<double(const Eigen::VectorXd&)>& objective,
              const Eigen::VectorXd& y0, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
              int population, int generations, double sigma0, std::uint64_t seed) {
  Run run;
  run.best = y0;
  double best_value = objective(y0);
  run.rmsd.push_back(std::sqrt(best_value));
  if (generations == 0) return run;
  policy::CmaesOptions co;
  co.population = population;
  co.seed = seed;
  co.max_generations = generations;
  co.bounds = policy::Bounds{lo, hi};
  policy::Cmaes es(y0, sigma0, co);
  std::vector<double> values;
  while (es.stop() == policy::StopReason::None) {
    const auto& cand = es.ask();
    values.resize(cand.size());
    for (std::size_t i = 0; i < cand.size(); ++i) values[i] = objective(cand[i]);
    es.tell(values);
    if (es.best_value() < best_value) {
      best_value = es.best_value();
      run.best = es.best_x();
    }
    run.rmsd.push_back(std::sqrt(best_value));
  }
  run.stop = es.stop();
  return run;
}

void check_refinement(const char* fn, std::span<const Vec3> points, const Ellipsoid& initial,
                      const HeadFitOptions& o) {
  o.validate();
  validate(initial);
  require(!points.empty(), fn, ": no points");
  for (std::size_t i = 0; i < points.size(); ++i)
    require(points[i].allFinite(), fn, ": point ", i, " is not finite");
}

}  // namespace

Refinement refine_thesis(std::span<const Vec3> upper, const Ellipsoid& e0, const Vec3& pivot,
                         const HeadFitOptions& o) {
  check_refinement("refine_thesis", upper, e0, o);
  require(pivot.allFinite(), "refine_thesis: the pivot is not finite");
  const std::vector<Vec3> sample = thinned(upper, o.max_points);
  const int n = o.fit_bc ? 5 : 4;
  Eigen::VectorXd scale(n), y0(n), lo(n), hi(n);
  scale.head<4>() << 0.01, 0.05, 0.01, 0.01;
  y0.head<4>() << e0.a, 0, 0, 0;
  lo.head<4>() << 0.5 * e0.a, -0.35, -0.05, -0.05;
  hi.head<4>() << 1.5 * e0.a, 0.35, 0.05, 0.05;
  if (o.fit_bc) {
    scale[4] = 0.01;
    y0[4] = e0.b;
    lo[4] = 0.7 * e0.b;
    hi[4] = 1.3 * e0.b;
  }
  const Run run = run_cmaes(
      [&](const Eigen::VectorXd& y) {
        return mean_loss(sample, thesis_ellipsoid(e0, pivot, scale.cwiseProduct(y)), o);
      },
      y0.cwiseQuotient(scale), lo.cwiseQuotient(scale), hi.cwiseQuotient(scale), o.population,
      o.generations, o.sigma0, o.seed);
  return {thesis_ellipsoid(e0, pivot, scale.cwiseProduct(run.best)), run.rmsd, run.stop};
}

Refinement refine_full(std::span<const Vec3> points, const Ellipsoid& e0, const HeadFitOptions& o) {
  check_refinement("refine_full", points, e0, o);
  const std::vector<Vec3> sample = thinned(points, o.max_points);
  Eigen::VectorXd sc(9), y0(9), lo(9), hi(9);
  sc << 0.01, 0.01, 0.01, 0.05, 0.05, 0.05, 0.01, 0.01, 0.01;
  y0 << 0, 0, 0, 0, 0, 0, e0.a, e0.b, e0.c;
  lo << -0.05, -0.05, -0.05, -0.5, -0.5, -0.5, 0.5 * e0.a, 0.5 * e0.b, 0.5 * e0.c;
  hi << 0.05, 0.05, 0.05, 0.5, 0.5, 0.5, 1.5 * e0.a, 1.5 * e0.b, 1.5 * e0.c;
  const Run run = run_cmaes(
      [&](const Eigen::VectorXd& y) {
        return mean_loss(sample, full_ellipsoid(e0, sc.cwiseProduct(y)), o);
      },
      y0.cwiseQuotient(sc), lo.cwiseQuotient(sc), hi.cwiseQuotient(sc), 0, o.full_generations,
      o.sigma0, o.seed + 1);
  return {full_ellipsoid(e0, sc.cwiseProduct(run.best)), run.rmsd, run.stop};
}

std::vector<SymmetryCandidate> symmetry_candidates(std::span<const Vec3> pts, const Vec3& viewpoint,
                                                   const HeadFitOptions& o) {
  o.validate();
  require(viewpoint.allFinite(), "symmetry_candidates: the viewpoint is not finite");
  if (pts.empty()) return {};
  const Extent ext = extent(pts);
  const Vec3& m = ext.centroid;
  const double yaw_view = std::atan2(viewpoint.y() - m.y(), viewpoint.x() - m.x());
  const int steps = static_cast<int>(std::floor(o.yaw_range_deg / o.yaw_step_deg));
  const int nyaw = 2 * steps + 1;
  const int band = std::max(1, static_cast<int>(std::lround(o.band_m / o.pixel_m)));
  const int shift = static_cast<int>(std::floor(2 * o.max_shift_m / o.pixel_m));  // half-cells
  const int nshift = 2 * shift + 1;
  std::vector<double> S(static_cast<std::size_t>(nyaw) * nshift, kInf);
  auto yaw_at = [&](int k) { return yaw_view + (k - steps) * o.yaw_step_deg * kPi / 180; };
  const std::vector<Vec3> sample = thinned(pts, o.max_image_points);
  RangeImage img;
  for (int k = 0; k < nyaw; ++k) {
    range_image(sample, m, horizontal(yaw_at(k)), ext.radius, ext.zmin, ext.zmax, o.pixel_m, img);
    const int centre = centre_column(img);
    for (int s = -shift; s <= shift; ++s)
      S[static_cast<std::size_t>(k) * nshift + s + shift] =
          symmetry_measure(img, 2 * centre + s, band, o.min_overlap);
  }
  // Local minima (8-neighbourhood; of equal neighbours the first counts), lowest first.
  std::vector<SymmetryCandidate> out;
  for (int k = 0; k < nyaw; ++k)
    for (int s = 0; s < nshift; ++s) {
      const double v = S[static_cast<std::size_t>(k) * nshift + s];
      if (!std::isfinite(v)) continue;
      bool is_min = true;
      for (int dk = -1; dk <= 1 && is_min; ++dk)
        for (int ds = -1; ds <= 1; ++ds) {
          if (dk == 0 && ds == 0) continue;
          const int kk = k + dk, ss = s + ds;
          if (kk < 0 || kk >= nyaw || ss < 0 || ss >= nshift) continue;
          const double w = S[static_cast<std::size_t>(kk) * nshift + ss];
          if (w < v || (w == v && (dk < 0 || (dk == 0 && ds < 0)))) {
            is_min = false;
            break;
          }
        }
      if (is_min) out.push_back({yaw_at(k), (s - shift) * o.pixel_m / 2, v});
    }
  std::sort(out.begin(), out.end(),
            [](const auto& x, const auto& y) { return x.measure_m < y.measure_m; });
  if (static_cast<int>(out.size()) > o.candidates)
    out.resize(static_cast<std::size_t>(o.candidates));
  return out;
}

HeadFit fit_head(std::span<const Vec3> pts, const Vec3& viewpoint, const HeadFitOptions& o,
                 std::span<const Vec3> other_views) {
  o.validate();
  require(viewpoint.allFinite(), "fit_head: the viewpoint is not finite");
  for (std::size_t i = 0; i < pts.size(); ++i)
    require(pts[i].allFinite(), "fit_head: point ", i, " is not finite");
  HeadFit f;
  f.points = static_cast<int>(pts.size());
  if (f.points < o.min_points)
    return refuse(f, HeadFitStatus::TooFewPoints,
                  str(f.points, " head points; the fit needs at least ", o.min_points));
  const Extent ext = extent(pts);
  const Vec3& m = ext.centroid;
  const double zmin = ext.zmin, zmax = ext.zmax, radius = ext.radius;
  if (viewpoint.z() <= m.z())
    return refuse(
        f, HeadFitStatus::ViewFromBelow,
        str("the camera (z = ", viewpoint.z(), " m) is not above the points' centroid (z = ", m.z(),
            " m): the top of the head is not seen"));

  // 2. Symmetry over (γ, a).
  auto t0 = std::chrono::steady_clock::now();
  const std::vector<SymmetryCandidate> cands = symmetry_candidates(pts, viewpoint, o);
  f.symmetry_ms = ms_since(t0);
  if (cands.empty())
    return refuse(f, HeadFitStatus::NoSymmetry,
                  str("no rotation within ", o.yaw_range_deg,
                      " deg of the camera's direction and no shift within ", o.max_shift_m,
                      " m has a defined symmetry measure"));

  // 3. Nose template along each candidate's mirror column.
  t0 = std::chrono::steady_clock::now();
  const Template T = nose_template(o);
  double best_ncc = -kInf;
  for (const auto& cand : cands) {
    RangeImage img = range_image(pts, m, horizontal(cand.yaw), radius, zmin, zmax, o.pixel_m);
    img.r = detail(img.r, img.cols, img.rows, o.detail_sigma_m / o.pixel_m);
    const int col = static_cast<int>(std::lround((cand.offset_m - img.s0) / img.h));
    for (int row = 0; row < img.rows; ++row) {
      if (std::isnan(img.at(row, col))) continue;
      const double c = ncc_at(img, T, row, col);
      if (c > best_ncc) {
        best_ncc = c;
        f.yaw = cand.yaw;
        f.symmetry_m = cand.measure_m;
        f.nose = pts[static_cast<std::size_t>(
            img.point[static_cast<std::size_t>(row) * img.cols + col])];
      }
    }
  }
  f.nose_ms = ms_since(t0);
  f.ncc = std::isfinite(best_ncc) ? best_ncc : 0.0;
  if (!(best_ncc >= o.min_ncc))
    return refuse(f, HeadFitStatus::NoFace,
                  str("no nose along the ", cands.size(),
                      " most symmetric mirror axes: best normalised cross-correlation ",
                      std::isfinite(best_ncc) ? best_ncc : -1.0, " < min_ncc ", o.min_ncc));

  // Refine the chosen plane's yaw and shift on a finer grid (beyond the thesis's 1° steps).
  if (o.refine_step_deg > 0) {
    t0 = std::chrono::steady_clock::now();
    const std::vector<Vec3> sample = thinned(pts, o.max_image_points);
    const int band = std::max(1, static_cast<int>(std::lround(o.band_m / o.pixel_m)));
    const int n = static_cast<int>(std::ceil(o.yaw_step_deg / o.refine_step_deg));
    const double yaw0 = f.yaw;
    for (int k = -n; k <= n; ++k) {
      const double yaw = yaw0 + k * o.refine_step_deg * kPi / 180;
      const RangeImage img = range_image(sample, m, horizontal(yaw), radius, zmin, zmax, o.pixel_m);
      const double off = (f.nose - m).dot(horizontal(yaw).cross(Vec3::UnitZ()));
      const int two_a = 2 * centre_column(img) + static_cast<int>(std::lround(2 * off / o.pixel_m));
      for (int ds = -2; ds <= 2; ++ds) {
        const double v = symmetry_measure(img, two_a + ds, band, o.min_overlap);
        if (v < f.symmetry_m) {
          f.symmetry_m = v;
          f.yaw = yaw;
        }
      }
    }
    f.symmetry_ms += ms_since(t0);
  }

  // 4. Tilt α from the cylinder.
  t0 = std::chrono::steady_clock::now();
  const Vec3 d = horizontal(f.yaw), u = d.cross(Vec3::UnitZ());
  std::vector<Vec3> face;
  for (const auto& p : pts) {
    const Vec3 x = p - f.nose;
    if (std::abs(x.dot(u)) <= 0.05 && x.z() >= -0.03 && x.z() <= 0.07 && x.norm() > 0.025 &&
        x.dot(d) <= 0)
      face.push_back(p);
  }
  if (face.size() < 20)
    return refuse(f, HeadFitStatus::NoFace,
                  str("only ", face.size(), " points around the nose tip for the tilt's cylinder"));
  face = thinned(face, o.max_points);
  CylinderFit cyl;
  const int na = static_cast<int>(std::floor(o.alpha_range_deg / o.alpha_step_deg));
  for (int k = -na; k <= na; ++k) {
    const CylinderFit c =
        fit_cylinder(face, f.nose, f.yaw, o.cylinder_radius_m, k * o.alpha_step_deg * kPi / 180);
    if (c.msd < cyl.msd) cyl = c;
  }
  {  // refine between the neighbouring steps
    const double step = o.alpha_step_deg * kPi / 180;
    const double lo = std::max(cyl.alpha - step, -na * step),
                 hi = std::min(cyl.alpha + step, na * step);
    if (hi > lo) {
      const double a = golden(
          [&](double al) { return fit_cylinder(face, f.nose, f.yaw, o.cylinder_radius_m, al).msd; },
          lo, hi, 20);
      const CylinderFit c = fit_cylinder(face, f.nose, f.yaw, o.cylinder_radius_m, a);
      if (c.msd < cyl.msd) cyl = c;
    }
  }
  f.alpha = cyl.alpha;
  f.alpha_ms = ms_since(t0);

  // 5. Proportions and eq. 6.4.
  Ellipsoid e0;
  e0.axes = frame_of(f.yaw, f.alpha);
  std::vector<double> heights, widths;
  for (const auto& p : pts) {
    const Vec3 x = p - f.nose;
    const double hgt = x.dot(e0.w());
    if (hgt <= 0) continue;
    heights.push_back(hgt);
    widths.push_back(std::abs(x.dot(e0.u())));
  }
  if (heights.size() < 50)
    return refuse(f, HeadFitStatus::TooFewPoints,
                  str(heights.size(), " points above the nose tip; the proportions need 50"));
  const double d_vert = quantile(heights, o.percentile);
  e0.b = e0.c = 0.75 * d_vert;
  e0.a = quantile(widths, o.percentile);
  e0.center = f.nose - e0.b * e0.v() + e0.c / 3 * e0.w();
  f.initial = e0;
  std::string why;
  if (!plausible(e0, o, why, "initial")) return refuse(f, HeadFitStatus::ImplausibleSize, why);

  // 6. Active-CMA-ES over (a, γ', C_v, C_w).
  t0 = std::chrono::steady_clock::now();
  std::vector<Vec3> upper = upper_points(pts, e0);
  for (std::size_t i = 0; i < other_views.size(); ++i) {
    require(other_views[i].allFinite(), "fit_head: point ", i, " of the other views is not finite");
    if ((other_views[i] - e0.center).dot(e0.w()) > 0) upper.push_back(other_views[i]);
  }
  f.upper_points = static_cast<int>(upper.size());
  if (f.upper_points < 100)
    return refuse(f, HeadFitStatus::TooFewPoints,
                  str(f.upper_points, " upper-head points; the fit needs at least 100"));
  Refinement r = refine_thesis(upper, e0, f.nose, o);
  if (o.full && o.full_generations > 0) {
    const Refinement r9 = refine_full(upper, r.ellipsoid, o);
    r.rmsd_per_generation.insert(r.rmsd_per_generation.end(), r9.rmsd_per_generation.begin() + 1,
                                 r9.rmsd_per_generation.end());
    r.ellipsoid = r9.ellipsoid;
    r.stop = r9.stop;
  }
  const Ellipsoid e = r.ellipsoid;
  f.rmsd_per_generation = std::move(r.rmsd_per_generation);
  f.stop = r.stop;
  f.cmaes_ms = ms_since(t0);
  f.ellipsoid = e;
  f.rmsd_m = rmsd(upper, e);
  int inliers = 0;
  for (const auto& p : upper)
    if (distance(e, p) <= 0.005) ++inliers;
  f.inlier_fraction = static_cast<double>(inliers) / static_cast<double>(upper.size());
  f.confidence = f.inlier_fraction * std::max(0.0, f.ncc);
  if (!plausible(e, o, why, "fitted")) return refuse(f, HeadFitStatus::ImplausibleSize, why);
  f.status = HeadFitStatus::Ok;
  return f;
}

HeadFit fit_head(const OrganizedCloud& cloud, const Eigen::AlignedBox3d& box, const Vec3& viewpoint,
                 const HeadFitOptions& options, std::span<const Vec3> other_views) {
  options.validate();
  return fit_head(head_region(cloud, box, options.region_link_m), viewpoint, options, other_views);
}

HeadFit fit_head(const HeadRegion& region, const Vec3& viewpoint, const HeadFitOptions& options,
                 std::span<const Vec3> other_views) {
  options.validate();
  if (region.second > options.max_second_fraction * static_cast<double>(region.points.size()) &&
      !region.points.empty()) {
    HeadFit f;
    f.points = static_cast<int>(region.points.size());
    return refuse(
        f, HeadFitStatus::SeveralBlobs,
        str("the region holds ", region.regions, " connected regions; the second largest (",
            region.second, " points) is more than ", options.max_second_fraction,
            " of the largest (", region.points.size(), ")"));
  }
  return fit_head(region.points, viewpoint, options, other_views);
}

}  // namespace hemline::head
