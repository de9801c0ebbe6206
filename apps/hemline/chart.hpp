// A simple line chart written both as SVG and PNG (the CLI's study figures: Figs. 6.4, 6.8).
#pragma once

#include <cstdio>
#include <filesystem>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "commands.hpp"
#include "hemline/io/output.hpp"

namespace hemline::cli {

inline const char* kColours[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b"};

inline cv::Scalar bgr(const std::string& hex) {
  const int v = std::stoi(hex.substr(1), nullptr, 16);
  return {static_cast<double>(v & 255), static_cast<double>((v >> 8) & 255),
          static_cast<double>(v >> 16)};
}

inline std::string tick(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// A simple line chart written both as SVG and PNG.
struct Chart {
  int w = 520, h = 360, left = 56, right = 16, top = 30, bottom = 46;
  double x0, x1, y0, y1;
  std::string title, xlabel, ylabel;
  std::ostringstream svg;
  cv::Mat img;
  Chart(double ax0, double ax1, double ay0, double ay1) : x0(ax0), x1(ax1), y0(ay0), y1(ay1) {
    img = cv::Mat(h, w, CV_8UC3, cv::Scalar(255, 255, 255));
  }
  cv::Point2d at(double x, double y) const {
    return {left + (x - x0) / (x1 - x0) * (w - left - right),
            h - bottom - (y - y0) / (y1 - y0) * (h - top - bottom)};
  }
  void text(double px, double py, const std::string& s, int size = 12, bool centre = false) {
    svg << "<text x=\"" << px << "\" y=\"" << py << "\" font-family=\"sans-serif\" font-size=\""
        << size << "\"" << (centre ? " text-anchor=\"middle\"" : "") << ">" << s << "</text>\n";
    const double scale = size / 28.0;
    int base = 0;
    const cv::Size ts = cv::getTextSize(s, cv::FONT_HERSHEY_SIMPLEX, scale, 1, &base);
    cv::putText(img, s, {static_cast<int>(centre ? px - ts.width / 2.0 : px), static_cast<int>(py)},
                cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0, 0, 0), 1, cv::LINE_AA);
  }
  void axes(int xticks, int yticks) {
    const auto a = at(x0, y0), b = at(x1, y1);
    svg << "<rect x=\"" << a.x << "\" y=\"" << b.y << "\" width=\"" << b.x - a.x << "\" height=\""
        << a.y - b.y << "\" fill=\"none\" stroke=\"black\"/>\n";
    cv::rectangle(img, cv::Point(static_cast<int>(a.x), static_cast<int>(b.y)),
                  cv::Point(static_cast<int>(b.x), static_cast<int>(a.y)), cv::Scalar(0, 0, 0));
    for (int i = 0; i <= xticks; ++i) {
      const double x = x0 + (x1 - x0) * i / xticks;
      const auto p = at(x, y0);
      text(p.x, p.y + 16, tick(x), 11, true);
    }
    for (int i = 0; i <= yticks; ++i) {
      const double y = y0 + (y1 - y0) * i / yticks;
      const auto p = at(x0, y);
      text(p.x - 40, p.y + 4, tick(y), 11);
    }
    text(w / 2.0, h - 8, xlabel, 12, true);
    text(6, 18, title, 13);
    svg << "<text x=\"14\" y=\"" << h / 2 << "\" font-family=\"sans-serif\" font-size=\"12\" "
        << "transform=\"rotate(-90 14 " << h / 2 << ")\" text-anchor=\"middle\">" << ylabel
        << "</text>\n";
  }
  void line(const std::vector<cv::Point2d>& data, const std::string& colour, double width = 2) {
    svg << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << width
        << "\" points=\"";
    std::vector<cv::Point> pts;
    for (const auto& d : data) {
      const auto p = at(d.x, d.y);
      svg << p.x << "," << p.y << " ";
      pts.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    }
    svg << "\"/>\n";
    cv::polylines(img, pts, false, bgr(colour), static_cast<int>(width), cv::LINE_AA);
  }
  void band(const std::vector<cv::Point2d>& lower, const std::vector<cv::Point2d>& upper,
            const std::string& colour) {
    std::vector<cv::Point> pts;
    svg << "<polygon fill=\"" << colour << "\" fill-opacity=\"0.35\" stroke=\"none\" points=\"";
    auto push = [&](const cv::Point2d& d) {
      const auto p = at(d.x, d.y);
      svg << p.x << "," << p.y << " ";
      pts.emplace_back(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y)));
    };
    for (const auto& d : lower) push(d);
    for (auto it = upper.rbegin(); it != upper.rend(); ++it) push(*it);
    svg << "\"/>\n";
    cv::Mat overlay = img.clone();
    cv::fillPoly(overlay, std::vector<std::vector<cv::Point>>{pts}, bgr(colour), cv::LINE_AA);
    cv::addWeighted(overlay, 0.35, img, 0.65, 0, img);
  }
  void dots(const std::vector<cv::Point2d>& data, const std::string& colour, double radius = 2) {
    for (const auto& d : data) {
      const auto p = at(d.x, d.y);
      svg << "<circle cx=\"" << p.x << "\" cy=\"" << p.y << "\" r=\"" << radius << "\" fill=\""
          << colour << "\"/>\n";
      cv::circle(img,
                 cv::Point(static_cast<int>(std::lround(p.x)), static_cast<int>(std::lround(p.y))),
                 static_cast<int>(std::lround(radius)), bgr(colour), cv::FILLED, cv::LINE_AA);
    }
  }
  /// A legend entry at row `row` in the right margin.
  void legend(int row, const std::string& label, const std::string& colour) {
    const double x = w - right + 8, y = top + 14 + 16 * row;
    svg << "<rect x=\"" << x << "\" y=\"" << y - 8 << "\" width=\"12\" height=\"8\" fill=\""
        << colour << "\"/>\n";
    cv::rectangle(img, cv::Point(static_cast<int>(x), static_cast<int>(y - 8)),
                  cv::Point(static_cast<int>(x + 12), static_cast<int>(y)), bgr(colour),
                  cv::FILLED);
    text(x + 16, y, label, 11);
  }
  void save(const std::filesystem::path& stem) {
    std::ostringstream text;
    text << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << w << "\" height=\"" << h
         << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
         << svg.str() << "</svg>\n";
    io::write_file_atomic(stem.string() + ".svg", text.str());
    write_png(stem.string() + ".png", img);
  }
};

}  // namespace hemline::cli
