#include "hemline/detect/figures.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/output.hpp"

namespace hemline::detect {
namespace {

constexpr double kTwoPi = 6.283185307179586;

// Writes an 8-bit 3-channel picture (channels in RGB order, as the frames' colour) to `file`,
// creating its directory.
void write_png(const std::filesystem::path& file, const cv::Mat& img) {
  ColorImage out(img.cols, img.rows);
  std::memcpy(out.data(), img.data, out.size() * 3);
  if (file.has_parent_path()) std::filesystem::create_directories(file.parent_path());
  io::write_color_png(file, out);
}

cv::Point px(const Eigen::Vector2d& p) {
  return {static_cast<int>(std::lround(p.x())), static_cast<int>(std::lround(p.y()))};
}

// An SVG drawing in plane coordinates (m), y up, fitted into a width × height box.
class Svg {
 public:
  Svg(double xmin, double ymin, double xmax, double ymax, double width)
      : x0_(xmin),
        y1_(ymax),
        s_(width / std::max(1e-9, xmax - xmin)),
        w_(width),
        h_(s_ * (ymax - ymin)) {}
  Eigen::Vector2d map(const Eigen::Vector2d& p) const {
    return {20 + s_ * (p.x() - x0_), 20 + s_ * (y1_ - p.y())};
  }
  void polyline(const std::vector<Eigen::Vector2d>& pts, bool closed, const char* color,
                double width, const char* fill = "none") {
    body_ << "<" << (closed ? "polygon" : "polyline") << " fill=\"" << fill << "\" stroke=\""
          << color << "\" stroke-width=\"" << width << "\" points=\"";
    for (const auto& p : pts) {
      const Eigen::Vector2d q = map(p);
      body_ << q.x() << "," << q.y() << " ";
    }
    body_ << "\"/>\n";
  }
  void text(const Eigen::Vector2d& p, const std::string& t, const char* color = "#000") {
    const Eigen::Vector2d q = map(p);
    body_ << "<text x=\"" << q.x() << "\" y=\"" << q.y() << "\" font-size=\"13\" fill=\"" << color
          << "\" font-family=\"sans-serif\">" << t << "</text>\n";
  }
  std::string str() const {
    std::ostringstream o;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w_ + 40 << "\" height=\""
      << h_ + 40 << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << body_.str() << "</svg>\n";
    return o.str();
  }

 private:
  double x0_, y1_, s_, w_, h_;
  std::ostringstream body_;
};

void write_text(const std::filesystem::path& p, const std::string& s) {
  io::write_file_atomic(p, s);
}

const GarmentTemplate* find_template(const std::vector<GarmentTemplate>& ts,
                                     const std::string& category) {
  for (const auto& t : ts)
    if (t.category == category) return &t;
  return nullptr;
}

}  // namespace

void write_spread_figures(const std::filesystem::path& dir, const Frame& frame,
                          const SpreadDetection& d, const std::vector<GarmentTemplate>& templates) {
  const int W = frame.cloud.width(), H = frame.cloud.height();
  require(frame.color.width() == W && frame.color.height() == H,
          "write_spread_figures: the frame needs a colour image of the cloud's size");
  std::filesystem::create_directories(dir);
  const cv::Mat color(H, W, CV_8UC3, const_cast<Rgb8*>(frame.color.data()));

  // Fig. 4.3: colour | pre-segmentation | GrabCut.
  if (d.segmentation.mask.size() == static_cast<std::size_t>(W) * H) {
    cv::Mat panel(H, 3 * W, CV_8UC3);
    color.copyTo(panel(cv::Rect(0, 0, W, H)));
    const BinaryImage* masks[2] = {&d.segmentation.depth_mask, &d.segmentation.mask};
    for (int k = 0; k < 2; ++k)
      for (int v = 0; v < H; ++v)
        for (int u = 0; u < W; ++u) {
          const std::uint8_t g = (*masks[k])(u, v) ? 70 : 200;
          panel.at<cv::Vec3b>(v, (k + 1) * W + u) = cv::Vec3b(g, g, g);
        }
    write_png(dir / "segmentation.png", panel);
  }

  // Figs. 4.6 / 5.7: the detection drawn over the colour image.
  {
    cv::Mat img = color.clone();
    auto proj = [&](const Eigen::Vector3d& p) { return px(frame.camera.project_world(p)); };
    if (!d.contour_px.empty()) {
      std::vector<cv::Point> c;
      for (const auto& p : d.contour_px) c.push_back(px(p));
      cv::polylines(img, std::vector<std::vector<cv::Point>>{c}, true, cv::Scalar(60, 220, 60), 1,
                    cv::LINE_AA);
    }
    for (const auto& q : d.polygon)
      cv::circle(img, proj(d.to_world(q)), 3, cv::Scalar(60, 255, 60), -1, cv::LINE_AA);
    for (const auto& o : d.openings) {
      std::vector<cv::Point> r;
      for (const auto& p : o.rectangle) r.push_back(proj(p));
      cv::polylines(img, std::vector<std::vector<cv::Point>>{r}, true, cv::Scalar(255, 40, 40), 2,
                    cv::LINE_AA);
    }
    for (const auto& e : d.skeleton_ends)
      cv::line(img, proj(d.skeleton_center), proj(e), cv::Scalar(255, 230, 0), 2, cv::LINE_AA);
    write_png(dir / "openings.png", img);
  }

  const GarmentTemplate* best = find_template(templates, d.category);
  if (d.polygon.size() >= 3) {
    // Figs. 4.5 / 5.6 in the plane frame.
    Eigen::Vector2d lo = d.polygon[0], hi = d.polygon[0];
    for (const auto& p : d.contour) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    Polygon2 overlay;
    if (best) {
      overlay = overlay_template(d.polygon, *best, d.match);
      for (const auto& p : overlay) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    }
    Svg svg(lo.x() - 0.02, lo.y() - 0.02, hi.x() + 0.02, hi.y() + 0.02, 700);
    svg.polyline(d.contour, true, "#9c9", 1);
    svg.polyline(d.polygon, true, "#0a0", 2);
    if (best) {
      svg.polyline(overlay, true, "#36c", 2);
      const int n = static_cast<int>(overlay.size());
      for (const auto& o : best->openings) {
        std::vector<Eigen::Vector2d> seg;
        for (int k = o.from;; k = (k + 1) % n) {
          seg.push_back(overlay[k]);
          if (k == o.to) break;
        }
        svg.polyline(seg, false, "#000", 3);
      }
      // The template's skeleton laid on (pink); the deformed one is drawn below (yellow).
      const Eigen::Vector2d c = overlay_point(d.polygon, *best, d.match, best->skeleton_center);
      for (const auto& e : best->skeleton_ends)
        svg.polyline({c, overlay_point(d.polygon, *best, d.match, e)}, false, "#f6c", 2);
    }
    const int n = static_cast<int>(d.polygon.size());
    for (const auto& o : d.openings) {
      std::vector<Eigen::Vector2d> seg;
      for (int k = o.segment.from;; k = (k + 1) % n) {
        seg.push_back(d.polygon[k]);
        if (k == o.segment.to) break;
      }
      svg.polyline(seg, false, "#e22", 3);
      svg.text(0.5 * (seg.front() + seg.back()), o.name, "#e22");
    }
    auto to_plane = [&](const Eigen::Vector3d& p) {
      const Eigen::Vector3d q = p - d.plane_origin;
      return Eigen::Vector2d(q.dot(d.plane_x), q.dot(d.plane_y));
    };
    for (const auto& e : d.skeleton_ends)
      svg.polyline({to_plane(d.skeleton_center), to_plane(e)}, false, "#db0", 3);
    svg.text(lo, d.category.empty() ? std::string("(no category)") : d.category);
    write_text(dir / "matching.svg", svg.str());

    // Fig. 4.4: turning functions, one panel per template.
    const TurningFunction tx = turning_function(d.polygon);
    std::ostringstream o;
    const double pw = 420, ph = 260;
    o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << pw * templates.size() + 20
      << "\" height=\"" << ph + 60
      << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
    for (std::size_t k = 0; k < templates.size(); ++k) {
      const TurningFunction ty = turning_function(templates[k].polygon);
      const TurningMatch m = match_turning(tx, ty);
      const double x0 = 10 + pw * k;
      double amin = 1e9, amax = -1e9;
      const int samples = 600;
      std::vector<std::pair<double, double>> yv(samples + 1);
      for (int i = 0; i <= samples; ++i) {
        const double s = static_cast<double>(i) / samples;
        yv[i] = {ty(std::min(s, 1 - 1e-12)), tx(std::min(s, 1 - 1e-12) + m.shift) + m.rotation};
        amin = std::min({amin, yv[i].first, yv[i].second});
        amax = std::max({amax, yv[i].first, yv[i].second});
      }
      auto X = [&](int i) { return x0 + 10 + (pw - 30) * i / samples; };
      auto Y = [&](double a) { return 30 + (ph - 20) * (amax - a) / std::max(1e-9, amax - amin); };
      o << "<polygon fill=\"#fcd\" stroke=\"none\" points=\"";
      for (int i = 0; i <= samples; ++i) o << X(i) << "," << Y(yv[i].first) << " ";
      for (int i = samples; i >= 0; --i) o << X(i) << "," << Y(yv[i].second) << " ";
      o << "\"/>\n";
      for (int c = 0; c < 2; ++c) {
        o << "<polyline fill=\"none\" stroke=\"" << (c ? "#0a0" : "#36c")
          << "\" stroke-width=\"2\" points=\"";
        for (int i = 0; i <= samples; ++i)
          o << X(i) << "," << Y(c ? yv[i].second : yv[i].first) << " ";
        o << "\"/>\n";
      }
      o << "<text x=\"" << x0 + 12 << "\" y=\"20\" font-size=\"13\" font-family=\"sans-serif\">"
        << templates[k].category << ": m = " << m.distance << " (u = " << m.shift
        << ", φ = " << m.rotation * 360 / kTwoPi << "°)</text>\n";
    }
    o << "<text x=\"10\" y=\"" << ph + 45
      << "\" font-size=\"12\" font-family=\"sans-serif\">blue: template θ_Y(s); green: θ_X(s + u) "
         "+ φ; pink: difference (eq. 4.8)</text>\n</svg>\n";
    write_text(dir / "turning.svg", o.str());
  }
}

void write_held_figure(const std::filesystem::path& file, const Frame& frame,
                       const HeldDetection& d, const std::vector<Eigen::Vector3d>& truth,
                       const BoundaryGrasp* grasp) {
  const int W = frame.depth.width(), H = frame.depth.height();
  require(d.edges.width() == W && d.edges.height() == H && d.thinned.width() == W &&
              d.thinned.height() == H,
          "write_held_figure: the detection's edge images must have the frame's size");
  cv::Mat panel(H, 3 * W, CV_8UC3, cv::Scalar(0, 0, 0));
  const bool has_color = frame.color.width() == W && frame.color.height() == H;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Rgb8 c = has_color ? frame.color(u, v) : Rgb8{90, 90, 90};
      panel.at<cv::Vec3b>(v, u) = cv::Vec3b(c.r, c.g, c.b);
      if (d.edges(u, v)) panel.at<cv::Vec3b>(v, W + u) = cv::Vec3b(255, 255, 255);
      if (d.thinned(u, v)) panel.at<cv::Vec3b>(v, 2 * W + u) = cv::Vec3b(200, 200, 200);
    }
  cv::Mat left = panel(cv::Rect(0, 0, W, H));
  auto proj = [&](const Eigen::Vector3d& p) { return px(frame.camera.project_world(p)); };
  auto loop = [&](const std::vector<Eigen::Vector3d>& pts, const cv::Scalar& col) {
    std::vector<cv::Point> c;
    for (const auto& p : pts) c.push_back(proj(p));
    if (c.size() >= 2)
      cv::polylines(left, std::vector<std::vector<cv::Point>>{c}, true, col, 1, cv::LINE_AA);
  };
  loop(truth, cv::Scalar(60, 230, 60));
  for (const auto& p : d.cycle_px) {
    panel.at<cv::Vec3b>(p.y(), p.x()) = cv::Vec3b(255, 30, 30);
    panel.at<cv::Vec3b>(p.y(), 2 * W + p.x()) = cv::Vec3b(255, 30, 30);
  }
  for (const auto& p : d.boundary) cv::circle(left, proj(p), 3, cv::Scalar(255, 230, 0), -1);
  if (grasp && grasp->found) {
    const auto& b = grasp->boundary;
    std::vector<cv::Point> seg;
    for (int i = grasp->segment.first;; i = (i + 1) % static_cast<int>(b.size())) {
      seg.push_back(proj(b[static_cast<std::size_t>(i)]));
      if (i == grasp->segment.last) break;
    }
    cv::polylines(left, std::vector<std::vector<cv::Point>>{seg}, false, cv::Scalar(40, 80, 255), 3,
                  cv::LINE_AA);
    cv::arrowedLine(left, proj(grasp->pre_grasp_position), proj(grasp->position),
                    cv::Scalar(0, 230, 230), 2, cv::LINE_AA, 0, 0.2);
  }
  write_png(file, panel);
}

void write_initial_grasp_figure(const std::filesystem::path& file, const Frame& frame,
                                const InitialGrasp& g) {
  const int W = frame.cloud.width(), H = frame.cloud.height();
  require(frame.color.width() == W && frame.color.height() == H,
          "write_initial_grasp_figure: the frame needs a colour image of the cloud's size");
  cv::Mat img = cv::Mat(H, W, CV_8UC3, const_cast<Rgb8*>(frame.color.data())).clone();
  auto proj = [&](const Eigen::Vector3d& p) { return px(frame.camera.project_world(p)); };
  const Eigen::Vector3d line0 = g.position.allFinite() && g.found
                                    ? g.mean + (g.position - g.mean).dot(g.v1) * g.v1
                                    : g.mean + 0.5 * std::sqrt(g.lambda1) * g.v1;
  for (int k = -8; k < 8; k += 2)
    cv::line(img, proj(line0 + 0.02 * k * g.v2), proj(line0 + 0.02 * (k + 1) * g.v2),
             cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  cv::arrowedLine(img, proj(g.mean), proj(g.mean + 2 * std::sqrt(g.lambda1) * g.v1),
                  cv::Scalar(220, 0, 220), 2, cv::LINE_AA, 0, 0.15);
  if (g.found) {
    cv::circle(img, proj(g.position), 4, cv::Scalar(60, 255, 60), -1, cv::LINE_AA);
    cv::arrowedLine(img, proj(g.position), proj(g.position + 0.06 * g.orientation),
                    cv::Scalar(255, 120, 200), 2, cv::LINE_AA, 0, 0.25);
  }
  write_png(file, img);
}

}  // namespace hemline::detect
