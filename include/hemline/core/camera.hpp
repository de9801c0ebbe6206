// Pinhole cameras, the Kinect v1 raw-depth model and depth-to-colour registration (thesis 4.1.1).
//
// Camera frame: the optical frame (x right, y down, z forward along the optical axis). Pixel
// coordinates (u, v) have their origin at the centre of the top-left pixel, so a 640 × 480 camera
// with a centred principal point has cx = 319.5, cy = 239.5. No lens distortion is modelled
// (the Kinect's depth and colour images are close to distortion-free after the factory
// rectification).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>

#include "hemline/core/cloud.hpp"
#include "hemline/core/image.hpp"
#include "hemline/core/pose.hpp"

namespace hemline {

struct Intrinsics {
  int width = 640;
  int height = 480;
  double fx = 525.0;  ///< focal length in pixels
  double fy = 525.0;
  double cx = 319.5;  ///< principal point in pixels
  double cy = 239.5;

  /// @throws InvalidArgument (naming `who`) unless sizes > 0, fx, fy > 0 and all values finite.
  void validate(const std::string& who) const;
  /// Intrinsics from the full horizontal and vertical fields of view (degrees), centred.
  static Intrinsics from_fov(int width, int height, double hfov_deg, double vfov_deg);
  /// Horizontal / vertical full field of view in degrees.
  double hfov_deg() const;
  double vfov_deg() const;
  friend bool operator==(const Intrinsics&, const Intrinsics&) = default;
};

/// Kinect v1 raw 11-bit depth value ↔ metres: z = 1 / (a · raw + b), raw = invalid_raw (2047)
/// means no measurement. Defaults are the widely used OpenKinect fit a = −0.0030711016,
/// b = 3.3309495161; both are configurable for a calibrated device. The model is only meaningful
/// while a · raw + b > 0 (raw < 1084 for the defaults), which covers 0.30 m .. ∞.
struct KinectDepthModel {
  double a = -0.0030711016;
  double b = 3.3309495161;
  std::uint16_t invalid_raw = 2047;

  /// Metres, or NaN for invalid_raw or raw values outside the model's range.
  /// @throws InvalidArgument if raw > 2047 (not an 11-bit value).
  double raw_to_metres(std::uint16_t raw) const;
  /// Nearest raw value for z metres; invalid_raw for NaN or z outside the representable range.
  std::uint16_t metres_to_raw(double z_m) const;
  /// Depth step between adjacent raw values at z (≈ |a| z² m): the quantisation of the sensor.
  double quantisation_step_m(double z_m) const;
  DepthImage to_metres(const RawDepthImage& raw) const;
  RawDepthImage to_raw(const DepthImage& depth) const;
  void validate(const std::string& who) const;
};

class Camera {
 public:
  /// A 640 × 480 camera with fx = fy = 525 at the world origin.
  Camera() = default;
  /// X_world_camera: the camera's pose in the world. @throws InvalidArgument on bad intrinsics.
  Camera(const Intrinsics& K, const Pose& X_world_camera);

  const Intrinsics& intrinsics() const { return K_; }
  const Pose& X_world_camera() const { return X_world_camera_; }
  void set_pose(const Pose& X_world_camera) { X_world_camera_ = X_world_camera; }

  /// Pixel (u, v) of a point in the camera frame; NaN pixel if the point is not in front (z <= 0).
  Eigen::Vector2d project(const Eigen::Vector3d& p_camera) const;
  /// Pixel of a point in the world frame.
  Eigen::Vector2d project_world(const Eigen::Vector3d& p_world) const;
  /// Camera-frame point at pixel (u, v) with depth z (metres along the optical axis).
  Eigen::Vector3d unproject(double u, double v, double z_m) const;
  /// Unit view-ray direction through pixel (u, v), camera frame.
  Eigen::Vector3d ray(double u, double v) const;
  /// True if (u, v) lies inside the image (pixel centres 0 .. width−1).
  bool in_image(const Eigen::Vector2d& uv) const;

  /// Organized cloud (same size as the image) of a depth image; NaN depth gives invalid points.
  /// @param depth  metric depth along the optical axis, the intrinsics' size.
  /// @param in_world  points in the world frame (default) or in the camera frame.
  /// @throws InvalidArgument if the depth image size differs from the intrinsics.
  OrganizedCloud depth_to_cloud(const DepthImage& depth, bool in_world = true) const;

  friend bool operator==(const Camera& a, const Camera& b);

 private:
  Intrinsics K_;
  Pose X_world_camera_{"world", "camera"};
};

/// Registers a depth image onto the colour camera (thesis 4.1.1): every valid depth pixel is
/// unprojected by `depth_camera`, transformed into the colour camera and projected; the result is a
/// depth image in the colour camera's pixel grid (depth along the colour camera's axis), keeping
/// the nearest surface where several depth pixels land on one colour pixel (z-buffer). Each depth
/// pixel is splatted onto the colour pixels its footprint covers, so a colour camera with a finer
/// pixel grid receives no holes. Colour pixels that no depth pixel reaches stay NaN.
/// @throws InvalidArgument if depth's size differs from depth_camera's intrinsics.
DepthImage register_depth_to_color(const DepthImage& depth, const Camera& depth_camera,
                                   const Camera& color_camera);

}  // namespace hemline
