// Depth and colour images as PNG files. PNGs are decoded by libpng with hemline's own error and
// warning handlers (a damaged file is an InvalidArgument naming it and libpng's reason; libpng's
// warnings about damaged ancillary chunks are not printed), other formats by OpenCV's codecs;
// every PNG is encoded in memory and written atomically (io/output.hpp).
#pragma once

#include <filesystem>

#include "hemline/core/image.hpp"

namespace hemline::io {

/// Metres per unit of a 16-bit depth PNG: millimetres (Kinect / OpenNI / CTU) ...
inline constexpr double kDepthScaleMillimetre = 0.001;
/// ... and the TUM RGB-D benchmark's 1/5000 m.
inline constexpr double kDepthScaleTum = 1.0 / 5000.0;

/// Reads a single-channel 16-bit PNG as depth in metres: value · metres_per_unit; 0 = invalid
/// (NaN).
/// @throws InvalidArgument if unreadable, not 16-bit single-channel, or metres_per_unit <= 0.
DepthImage read_depth_png(const std::filesystem::path& path, double metres_per_unit);
/// Writes depth as a 16-bit PNG, round(z / metres_per_unit); NaN → 0.
/// @throws InvalidArgument if a depth does not fit in 1..65535 units.
void write_depth_png(const std::filesystem::path& path, const DepthImage& depth,
                     double metres_per_unit);
/// Label images (ground-truth ids) as 16-bit single-channel PNG.
/// @throws InvalidArgument if a label exceeds 65535 (write) or the PNG is not 16-bit (read).
void write_label_png(const std::filesystem::path& path, const LabelImage& labels);
LabelImage read_label_png(const std::filesystem::path& path);
/// Reads an 8-bit grey, RGB or RGBA PNG/JPEG as RGB (alpha dropped).
ColorImage read_color_image(const std::filesystem::path& path);
void write_color_png(const std::filesystem::path& path, const ColorImage& image);
/// What an image file holds, without converting it: size, channels (1 grey, 2 grey + alpha,
/// 3 RGB, 4 RGBA) and bits per channel (8 or 16); for a single-channel 16-bit image, the number
/// of non-zero pixels and their range.
struct ImageInfo {
  int width = 0, height = 0, channels = 0, bits = 0;
  std::size_t nonzero = 0;
  unsigned min_nonzero = 0, max_nonzero = 0;
};
/// @throws InvalidArgument if the file is unreadable or not a PNG/JPEG it can decode.
ImageInfo read_image_info(const std::filesystem::path& path);

/// Colour preview of a depth image (turbo colour map over [z_min, z_max], invalid = black).
/// With z_min >= z_max the range of the valid depths is used.
ColorImage colorize_depth(const DepthImage& depth, double z_min_m = 0.0, double z_max_m = 0.0);

}  // namespace hemline::io
