// Hybrid foreground–background segmentation of a garment lying on a support surface (thesis
// 4.2.2): the cloud is cut slightly above the plane (depth pre-segmentation), and the result
// initialises GrabCut (OpenCV) on the registered colour image.
//
// Speed: GrabCut runs on the bounding box of the pre-segmentation (grown by `margin_px`),
// optionally scaled down, and only pixels within `band_px` of the pre-segmentation's boundary
// are left to GrabCut ("probably" labels); pixels farther inside or outside keep the depth label.
// band_px = 0 lets GrabCut relabel the whole box, as in the thesis.
#pragma once

#include <cstdint>

#include <string>

#include "hemline/core/frame.hpp"
#include "hemline/core/image.hpp"
#include "hemline/vision/plane.hpp"

namespace hemline::vision {

struct HybridSegmentationOptions {
  double cut_height_m = 0.006;  ///< points farther than this above the plane are foreground
  bool grabcut = true;          ///< false: the depth pre-segmentation is the result
  int iterations = 1;           ///< GrabCut iterations
  int band_px = 4;              ///< GrabCut decides only within this distance of the boundary
  int margin_px = 20;           ///< bounding box growth around the pre-segmentation
  double scale = 0.5;           ///< GrabCut image scale in (0, 1]; 1 = full resolution
  void validate(const std::string& who) const;
};

struct HybridSegmentation {
  BinaryImage depth_mask;  ///< 1 = above the cut (pre-segmentation)
  BinaryImage mask;        ///< 1 = foreground after GrabCut (= depth_mask without GrabCut)
  int grabcut_pixels = 0;  ///< pixels GrabCut worked on (box area at its scale)
};

/// The plane's normal must point to the side the garment is on. Pixels without a point are
/// background for the depth cut. @throws InvalidArgument if the frame has no organized cloud,
/// GrabCut is asked for but the frame has no colour image of the cloud's size, or for invalid
/// options.
HybridSegmentation segment_above_plane(const Frame& frame, const Plane& plane,
                                       const HybridSegmentationOptions& options = {});

/// Seeds OpenCV's per-thread random generator (cv::theRNG(), from which GrabCut's k-means draws its
/// initial colour clusters) for the scope and restores it after: a GrabCut then gives the same
/// result whatever ran before it on the thread (without it a study's results depended on the
/// order and the thread its scenes ran on).
class ScopedOpenCvSeed {
 public:
  /// The seed hemline's GrabCuts use: cv::RNG's default state, so every call gives what a fresh
  /// thread's first call gave.
  static constexpr std::uint64_t kGrabCut = 0xffffffffULL;

  explicit ScopedOpenCvSeed(std::uint64_t seed);
  ~ScopedOpenCvSeed();
  ScopedOpenCvSeed(const ScopedOpenCvSeed&) = delete;
  ScopedOpenCvSeed& operator=(const ScopedOpenCvSeed&) = delete;

 private:
  std::uint64_t saved_;
};

}  // namespace hemline::vision
