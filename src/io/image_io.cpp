#include "hemline/io/image_io.hpp"

#include <png.h>
#include <cmath>
#include <limits>

#include <algorithm>
#include <csetjmp>
#include <cstring>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "file.hpp"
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

// libpng reports through callbacks: errors longjmp back here with their message, warnings (about
// damaged ancillary chunks, which libpng skips) are kept silent.
struct PngRead {
  std::string error;
  std::jmp_buf jump;
};
void png_error_handler(png_structp png, png_const_charp msg) {
  auto* r = static_cast<PngRead*>(png_get_error_ptr(png));
  r->error = msg ? msg : "unknown error";
  std::longjmp(r->jump, 1);
}
void png_warning_handler(png_structp, png_const_charp) {}

struct PngSource {
  const std::uint8_t* data;
  std::size_t size, pos;
};
void png_read_from(png_structp png, png_bytep out, png_size_t n) {
  auto* s = static_cast<PngSource*>(png_get_io_ptr(png));
  if (n > s->size - s->pos) png_error(png, "the file ends early (truncated?)");
  std::memcpy(out, s->data + s->pos, n);
  s->pos += n;
}

bool is_png(const std::vector<std::uint8_t>& bytes) {
  return bytes.size() >= 8 && png_sig_cmp(bytes.data(), 0, 8) == 0;
}

// Decodes a PNG as OpenCV would with IMREAD_UNCHANGED (grey, grey+alpha, BGR, BGRA; 8 or 16 bits
// per channel; palettes expanded, sub-byte grey widened to 8 bits), or with `color` as 8-bit BGR.
cv::Mat decode_png(const std::vector<std::uint8_t>& bytes, const std::string& src, bool color) {
  PngRead r;
  png_structp png =
      png_create_read_struct(PNG_LIBPNG_VER_STRING, &r, png_error_handler, png_warning_handler);
  require(png != nullptr, src, ": cannot decode the image (libpng could not start)");
  png_infop info = png_create_info_struct(png);
  PngSource source{bytes.data(), bytes.size(), 0};
  // Declared before setjmp: a jump back from libpng must not skip any object's destructor.
  cv::Mat out;
  std::vector<png_bytep> rows;
  if (setjmp(r.jump)) {
    png_destroy_read_struct(&png, &info, nullptr);
    fail(src, ": cannot decode the image: ", r.error);
  }
  if (!info) png_error(png, "out of memory");
  png_set_read_fn(png, &source, png_read_from);
  png_read_info(png, info);
  const int type = png_get_color_type(png, info);
  int depth = png_get_bit_depth(png, info);
  if (type == PNG_COLOR_TYPE_PALETTE) png_set_palette_to_rgb(png);
  if (type == PNG_COLOR_TYPE_GRAY && depth < 8) png_set_expand_gray_1_2_4_to_8(png);
  if (png_get_valid(png, info, PNG_INFO_tRNS)) png_set_tRNS_to_alpha(png);
  if (depth == 16) png_set_swap(png);  // PNG is big-endian
  if (color) {
    if (depth == 16) png_set_strip_16(png);
    if (type == PNG_COLOR_TYPE_GRAY || type == PNG_COLOR_TYPE_GRAY_ALPHA) png_set_gray_to_rgb(png);
    png_set_strip_alpha(png);
  }
  png_set_bgr(png);
  png_set_interlace_handling(png);
  png_read_update_info(png, info);
  const int w = static_cast<int>(png_get_image_width(png, info));
  const int h = static_cast<int>(png_get_image_height(png, info));
  const int ch = png_get_channels(png, info);
  depth = png_get_bit_depth(png, info);
  if (static_cast<double>(w) * h * ch * (depth / 8) > 4.0e9)
    png_error(png, "the image is larger than 4 GB");
  out = cv::Mat(h, w, CV_MAKETYPE(depth == 16 ? CV_16U : CV_8U, ch));
  rows.resize(static_cast<std::size_t>(h));
  for (int y = 0; y < h; ++y) rows[static_cast<std::size_t>(y)] = out.ptr<png_byte>(y);
  png_read_image(png, rows.data());
  png_read_end(png, nullptr);
  png_destroy_read_struct(&png, &info, nullptr);
  return out;
}

/// The image of a file: PNG through libpng (above), other formats through OpenCV.
cv::Mat read_image(const std::filesystem::path& path, bool color) {
  check_readable(path);
  const std::vector<std::uint8_t> bytes = detail::read_bytes(path);
  if (is_png(bytes)) return decode_png(bytes, path.string(), color);
  const cv::Mat m = cv::imdecode(bytes, color ? cv::IMREAD_COLOR : cv::IMREAD_UNCHANGED);
  require(!m.empty(), path.string(), ": cannot decode the image (corrupt or unsupported format)");
  return m;
}

}  // namespace

ImageInfo read_image_info(const std::filesystem::path& path) {
  const cv::Mat m = read_image(path, false);
  ImageInfo i;
  i.width = m.cols;
  i.height = m.rows;
  i.channels = m.channels();
  i.bits = static_cast<int>(m.elemSize1() * 8);
  if (m.type() == CV_16UC1) {
    unsigned lo = 65535, hi = 0;
    for (int v = 0; v < m.rows; ++v)
      for (int u = 0; u < m.cols; ++u) {
        const unsigned d = m.at<std::uint16_t>(v, u);
        if (d == 0) continue;
        ++i.nonzero;
        lo = std::min(lo, d);
        hi = std::max(hi, d);
      }
    if (i.nonzero > 0) i.min_nonzero = lo, i.max_nonzero = hi;
  }
  return i;
}

DepthImage read_depth_png(const std::filesystem::path& path, double metres_per_unit) {
  require(std::isfinite(metres_per_unit) && metres_per_unit > 0,
          "read_depth_png: metres_per_unit = ", metres_per_unit, " must be finite and > 0");
  const cv::Mat m = read_image(path, false);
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
  const cv::Mat m = read_image(path, false);
  require(m.type() == CV_16UC1, path.string(), ": label PNG must be 16-bit single-channel");
  LabelImage out(m.cols, m.rows, 0);
  for (int v = 0; v < m.rows; ++v) {
    const auto* row = m.ptr<std::uint16_t>(v);
    for (int u = 0; u < m.cols; ++u) out(u, v) = row[u];
  }
  return out;
}

ColorImage read_color_image(const std::filesystem::path& path) {
  const cv::Mat m = read_image(path, true);  // 8-bit BGR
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
