#include "hemline/vision/segmentation.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "hemline/core/error.hpp"

namespace hemline::vision {

void HybridSegmentationOptions::validate(const std::string& who) const {
  require(std::isfinite(cut_height_m), who, ": cut height must be finite");
  require(iterations >= 1, who, ": GrabCut iterations ", iterations, " must be >= 1");
  require(band_px >= 0, who, ": GrabCut band ", band_px, " px must be >= 0");
  require(margin_px >= 0, who, ": GrabCut margin ", margin_px, " px must be >= 0");
  require(std::isfinite(scale) && scale > 0 && scale <= 1, who, ": GrabCut scale ", scale,
          " must be in (0, 1]");
}

HybridSegmentation segment_above_plane(const Frame& frame, const Plane& plane,
                                       const HybridSegmentationOptions& o) {
  o.validate("segment_above_plane");
  const OrganizedCloud& cloud = frame.cloud;
  require(cloud.is_organized() && cloud.size() > 0,
          "segment_above_plane: the frame needs an organized cloud");
  const int W = cloud.width(), H = cloud.height();
  require(plane.normal.allFinite() && std::abs(plane.normal.norm() - 1) < 1e-6 &&
              std::isfinite(plane.d),
          "segment_above_plane: the plane needs a finite unit normal");
  HybridSegmentation out;
  out.depth_mask = BinaryImage(W, H, 0);
  int u0 = W, v0 = H, u1 = -1, v1 = -1;
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3f& p = cloud.xyz()[static_cast<std::size_t>(v) * W + u];
      if (!p.allFinite() || plane.signed_distance(p.cast<double>()) <= o.cut_height_m) continue;
      out.depth_mask(u, v) = 1;
      u0 = std::min(u0, u), v0 = std::min(v0, v), u1 = std::max(u1, u), v1 = std::max(v1, v);
    }
  out.mask = out.depth_mask;
  if (!o.grabcut || u1 < 0) return out;
  require(frame.color.width() == W && frame.color.height() == H,
          "segment_above_plane: GrabCut needs a colour image of the cloud's size (", W, " x ", H,
          "), got ", frame.color.width(), " x ", frame.color.height());

  // The box around the pre-segmentation, at GrabCut's scale.
  const cv::Rect box(
      cv::Point(std::max(0, u0 - o.margin_px), std::max(0, v0 - o.margin_px)),
      cv::Point(std::min(W, u1 + 1 + o.margin_px), std::min(H, v1 + 1 + o.margin_px)));
  const cv::Mat color(H, W, CV_8UC3, const_cast<Rgb8*>(frame.color.data()));
  const cv::Mat pre(H, W, CV_8UC1, out.depth_mask.data());
  cv::Mat img, lab;
  // OpenCV's GMMs see colour in any channel order; the frame's RGB is passed as is.
  if (o.scale < 1) {
    cv::resize(color(box), img, cv::Size(), o.scale, o.scale, cv::INTER_AREA);
    cv::resize(pre(box), lab, img.size(), 0, 0, cv::INTER_NEAREST);
  } else {
    img = color(box).clone();
    lab = pre(box).clone();
  }
  cv::Mat mask(img.size(), CV_8UC1);
  if (o.band_px > 0) {
    // Distance (at this scale) to the other label decides which pixels are left to GrabCut.
    const int band = std::max(1, static_cast<int>(std::lround(o.band_px * o.scale)));
    cv::Mat inside, outside, inv;
    cv::distanceTransform(lab, inside, cv::DIST_L2, 3);
    cv::compare(lab, 0, inv, cv::CMP_EQ);
    cv::distanceTransform(inv, outside, cv::DIST_L2, 3);
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x) {
        const bool fg = lab.at<std::uint8_t>(y, x) != 0;
        const float d = fg ? inside.at<float>(y, x) : outside.at<float>(y, x);
        mask.at<std::uint8_t>(y, x) =
            d > band ? (fg ? cv::GC_FGD : cv::GC_BGD) : (fg ? cv::GC_PR_FGD : cv::GC_PR_BGD);
      }
  } else {
    for (int y = 0; y < img.rows; ++y)
      for (int x = 0; x < img.cols; ++x)
        mask.at<std::uint8_t>(y, x) = lab.at<std::uint8_t>(y, x) ? cv::GC_PR_FGD : cv::GC_PR_BGD;
  }
  // GrabCut needs samples of both models; a box without background (or foreground) keeps the
  // depth labels.
  const int fg_seeds = cv::countNonZero((mask == cv::GC_FGD) | (mask == cv::GC_PR_FGD));
  if (fg_seeds == 0 || fg_seeds == img.rows * img.cols) return out;
  cv::Mat bgd, fgd;
  {
    const ScopedOpenCvSeed seed(ScopedOpenCvSeed::kGrabCut);  // the same k-means every call
    cv::grabCut(img, mask, cv::Rect(), bgd, fgd, o.iterations, cv::GC_INIT_WITH_MASK);
  }
  out.grabcut_pixels = img.rows * img.cols;
  cv::Mat fg = (mask == cv::GC_FGD) | (mask == cv::GC_PR_FGD);
  if (o.scale < 1) cv::resize(fg, fg, box.size(), 0, 0, cv::INTER_NEAREST);
  std::fill(out.mask.pixels().begin(), out.mask.pixels().end(), 0);
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x)
      out.mask(box.x + x, box.y + y) = fg.at<std::uint8_t>(y, x) ? 1 : 0;
  return out;
}

ScopedOpenCvSeed::ScopedOpenCvSeed(std::uint64_t seed) : saved_(cv::theRNG().state) {
  cv::theRNG().state = seed;
}

ScopedOpenCvSeed::~ScopedOpenCvSeed() {
  cv::theRNG().state = saved_;
}

}  // namespace hemline::vision
