// Surface-normal edges of a depth image (thesis 4.3.2 after Ückermann et al. 2012, ref. [132]):
// temporal averaging (motion-aware), a median filter, per-pixel normals from the plane through
// neighbouring points, the mean dot product with the normals of the 8 neighbours, and a threshold
// on it. Pixels with depth whose normal cannot be formed (a neighbour without depth: the
// silhouette against nothing) are edges too; pixels within normal_range of the image border are
// never edges (except, with jumps, as occluding boundaries).
#pragma once

#include <string>

#include "hemline/core/camera.hpp"
#include "hemline/core/image.hpp"

namespace hemline::vision {

struct DepthEdgeOptions {
  int median = 3;           ///< median filter size (odd; 1 = none)
  int normal_range = 2;     ///< normal from the points ± this many pixels away in u and in v
  int angle_range = 3;      ///< the 8 neighbours compared are this many pixels away
  double threshold = 0.89;  ///< edge where the mean cosine is below this
  /// 0: the plain detector (Ückermann's). > 0: depth jumps split the surfaces — a neighbour whose
  /// depth differs from the pixel's by more than jump_factor · z lies on another surface, so
  /// normals use the one-sided difference on the pixel's side, the mean cosine only neighbours
  /// on the same surface, and the near side of a jump (a pixel with a farther surface or no
  /// depth among its 8 direct neighbours) is an edge: occluding boundaries come out one pixel
  /// wide instead of as a band 2 · (normal_range + angle_range) wide, so a narrow opening seen
  /// behind its rim keeps its hole (PCL's depth-change factor is the same idea, 0.02).
  double jump_factor = 0.0;
  int threads = 0;  ///< ≤ 0: all cores
  void validate(const std::string& who) const;
};

/// Edges (1) of a metric depth image (NaN = no depth) seen by `camera`.
/// @throws InvalidArgument for a depth image whose size differs from the camera's, or bad options.
BinaryImage depth_normal_edges(const DepthImage& depth, const Camera& camera,
                               const DepthEdgeOptions& options = {});

/// Running average of depth frames that forgets a pixel's history when it moves: a new value
/// farther than `motion_m` from the mean restarts that pixel's average (Ückermann's temporal
/// smoothing without blurring what moves). Keeps at most `frames` values per pixel (as a
/// moving average with weight 1/frames once full).
class DepthAverager {
 public:
  explicit DepthAverager(int frames = 4, double motion_m = 0.01);
  /// @throws InvalidArgument if the size differs from the first frame's.
  void add(const DepthImage& depth);
  const DepthImage& mean() const { return mean_; }
  void reset();

 private:
  int frames_;
  double motion_;
  DepthImage mean_;
  Image<std::uint16_t> count_;
};

}  // namespace hemline::vision
