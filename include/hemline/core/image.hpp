// Images: row-major, pixel (u, v) = (column, row), origin at the top-left pixel.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "hemline/core/error.hpp"

namespace hemline {

/// 8-bit RGB colour.
struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

/// A width × height grid of pixels of type T. Empty (0 × 0) by default.
template <class T>
class Image {
 public:
  using value_type = T;
  Image() = default;
  /// @throws InvalidArgument if width or height is negative.
  Image(int width, int height, T fill = T{}) : width_(width), height_(height) {
    require(width >= 0 && height >= 0, "Image: size ", width, " x ", height,
            " must be non-negative");
    data_.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height), fill);
  }

  int width() const { return width_; }
  int height() const { return height_; }
  std::size_t size() const { return data_.size(); }
  bool empty() const { return data_.empty(); }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width_ && v < height_; }

  /// Unchecked access to pixel (u, v).
  T& operator()(int u, int v) { return data_[index(u, v)]; }
  const T& operator()(int u, int v) const { return data_[index(u, v)]; }
  /// Checked access. @throws InvalidArgument outside the image.
  T& at(int u, int v) {
    check(u, v);
    return data_[index(u, v)];
  }
  const T& at(int u, int v) const {
    check(u, v);
    return data_[index(u, v)];
  }

  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  std::vector<T>& pixels() { return data_; }
  const std::vector<T>& pixels() const { return data_; }

  friend bool operator==(const Image&, const Image&) = default;

 private:
  std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(u);
  }
  void check(int u, int v) const {
    require(contains(u, v), "Image::at: pixel (", u, ", ", v, ") outside ", width_, " x ", height_);
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<T> data_;
};

/// Depth along the camera's optical axis in metres; NaN = no measurement.
using DepthImage = Image<float>;
/// Raw 11-bit Kinect v1 depth values (0..2047, 2047 = invalid); see KinectDepthModel.
using RawDepthImage = Image<std::uint16_t>;
using ColorImage = Image<Rgb8>;
using LabelImage = Image<std::uint32_t>;
/// Binary mask: 0 = off, 1 = on.
using BinaryImage = Image<std::uint8_t>;

/// A rectangle of pixels [u0, u1) × [v0, v1) (e.g. a region of interest).
struct PixelBox {
  int u0 = 0, v0 = 0, u1 = 0, v1 = 0;
  bool empty() const { return u0 >= u1 || v0 >= v1; }
};

}  // namespace hemline
