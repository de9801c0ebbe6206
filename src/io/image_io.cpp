#include "hemline/io/image_io.hpp"

#include <cmath>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "hemline/core/error.hpp"
#include "hemline/io/output.hpp"

namespace hemline::io {

namespace {

// Encodes in memory, then writes atomically: a failed write leaves the old file as it was.
void write_png(const std::filesystem::path& path, const cv::Mat& m) {
  std::vector<std::uint8_t> buf;
  require(cv::imencode(".png", m, buf), path.string(), ": cannot encode the image as PNG");
  write_file_atomic(path, buf);
}

}  // namespace

namespace {
void check_readable(const std::filesystem::path& path) {
  check_input_file(path);
}
}  // namespace

DepthImage read_depth_png(const std::filesystem::path& path, double metres_per_unit) {
  require(std::isfinite(metres_per_unit) && metres_per_unit > 0,
          "read_depth_png: metres_per_unit = ", metres_per_unit, " must be finite and > 0");
  check_readable(path);
  const cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  require(!m.empty(), path.string(), ": cannot decode the image (corrupt or unsupported format)");
  require(m.type() == CV_16UC1, path.string(), ": depth PNG must be 16-bit single-channel, got ",
          m.channels(), " channel(s) of ", m.elemSize1() * 8, "-bit");
  DepthImage d(m.cols, m.rows, std::numeric_limits<float>::quiet_NaN());
  for (int v = 0; v < m.rows; ++v) {
    const auto* row = m.ptr<std::uint16_t>(v);
    for (int u = 0; u < m.cols; ++u)
      if (row[u] != 0) d(u, v) = static_cast<float>(row[u] * metres_per_unit);
  }
  return d;
}

void write_depth_png(const std::filesystem::path& path, const DepthImage& depth,
                     double metres_per_unit) {
  require(std::isfinite(metres_per_unit) && metres_per_unit > 0,
          "write_depth_png: metres_per_unit = ", metres_per_unit, " must be finite and > 0");
  require(!depth.empty(), "write_depth_png: depth image is empty");
  cv::Mat m(depth.height(), depth.width(), CV_16UC1);
  for (int v = 0; v < depth.height(); ++v) {
    auto* row = m.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth.width(); ++u) {
      const float z = depth(u, v);
      if (std::isnan(z)) {
        row[u] = 0;
        continue;
      }
      const double q = std::round(z / metres_per_unit);
      require(q >= 1 && q <= 65535, "write_depth_png: depth ", z, " m at pixel (", u, ", ", v,
              ") does not fit in 1..65535 units of ", metres_per_unit, " m");
      row[u] = static_cast<std::uint16_t>(q);
    }
  }
  write_png(path, m);
}

void write_label_png(const std::filesystem::path& path, const LabelImage& labels) {
  require(!labels.empty(), "write_label_png: label image is empty");
  cv::Mat m(labels.height(), labels.width(), CV_16UC1);
  for (int v = 0; v < labels.height(); ++v) {
    auto* row = m.ptr<std::uint16_t>(v);
    for (int u = 0; u < labels.width(); ++u) {
      const std::uint32_t l = labels(u, v);
      require(l <= 65535, "write_label_png: label ", l, " at pixel (", u, ", ", v,
              ") does not fit in 16 bits");
      row[u] = static_cast<std::uint16_t>(l);
    }
  }
  write_png(path, m);
}

LabelImage read_label_png(const std::filesystem::path& path) {
  check_readable(path);
  const cv::Mat m = cv::imread(path.string(), cv::IMREAD_UNCHANGED);
  require(!m.empty(), path.string(), ": cannot decode the image (corrupt or unsupported format)");
  require(m.type() == CV_16UC1, path.string(), ": label PNG must be 16-bit single-channel");
  LabelImage out(m.cols, m.rows, 0);
  for (int v = 0; v < m.rows; ++v) {
    const auto* row = m.ptr<std::uint16_t>(v);
    for (int u = 0; u < m.cols; ++u) out(u, v) = row[u];
  }
  return out;
}

ColorImage read_color_image(const std::filesystem::path& path) {
  check_readable(path);
  const cv::Mat m = cv::imread(path.string(), cv::IMREAD_COLOR);  // 8-bit BGR
  require(!m.empty(), path.string(), ": cannot decode the image (corrupt or unsupported format)");
  ColorImage img(m.cols, m.rows);
  for (int v = 0; v < m.rows; ++v) {
    const auto* row = m.ptr<cv::Vec3b>(v);
    for (int u = 0; u < m.cols; ++u) img(u, v) = Rgb8{row[u][2], row[u][1], row[u][0]};
  }
  return img;
}

void write_color_png(const std::filesystem::path& path, const ColorImage& image) {
  require(!image.empty(), "write_color_png: image is empty");
  cv::Mat m(image.height(), image.width(), CV_8UC3);
  for (int v = 0; v < image.height(); ++v) {
    auto* row = m.ptr<cv::Vec3b>(v);
    for (int u = 0; u < image.width(); ++u) {
      const Rgb8 c = image(u, v);
      row[u] = cv::Vec3b(c.b, c.g, c.r);
    }
  }
  write_png(path, m);
}

ColorImage colorize_depth(const DepthImage& depth, double z_min, double z_max) {
  if (!(z_min < z_max)) {
    z_min = std::numeric_limits<double>::infinity();
    z_max = -z_min;
    for (float z : depth.pixels())
      if (std::isfinite(z)) {
        z_min = std::min<double>(z_min, z);
        z_max = std::max<double>(z_max, z);
      }
    if (!(z_min < z_max)) {
      z_min = 0;
      z_max = 1;
    }
  }
  cv::Mat grey(depth.height(), depth.width(), CV_8UC1);
  for (int v = 0; v < depth.height(); ++v)
    for (int u = 0; u < depth.width(); ++u) {
      const double t = (depth(u, v) - z_min) / (z_max - z_min);
      grey.at<std::uint8_t>(v, u) =
          std::isfinite(t) ? static_cast<std::uint8_t>(std::lround(std::clamp(t, 0.0, 1.0) * 255))
                           : 0;
    }
  cv::Mat bgr;
  cv::applyColorMap(grey, bgr, cv::COLORMAP_TURBO);
  ColorImage out(depth.width(), depth.height());
  for (int v = 0; v < depth.height(); ++v)
    for (int u = 0; u < depth.width(); ++u) {
      if (!std::isfinite(depth(u, v))) continue;  // invalid stays black
      const auto c = bgr.at<cv::Vec3b>(v, u);
      out(u, v) = Rgb8{c[2], c[1], c[0]};
    }
  return out;
}

}  // namespace hemline::io
