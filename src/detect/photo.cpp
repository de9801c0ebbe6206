#include "hemline/detect/photo.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "hemline/core/error.hpp"
#include "hemline/vision/segmentation.hpp"

namespace hemline::detect {

void PhotoOptions::validate(const std::string& who) const {
  require(std::isfinite(margin) && margin > 0 && margin < 0.5, who, ": margin ", margin,
          " must be in (0, 0.5)");
  require(std::isfinite(scale) && scale > 0 && scale <= 1, who, ": scale ", scale,
          " must be in (0, 1]");
  require(iterations >= 1, who, ": iterations must be >= 1");
  require(std::isfinite(spacing_px) && spacing_px > 0, who, ": spacing must be > 0");
  corners.validate(who.c_str());
}

PhotoDetection classify_photo(const ColorImage& image,
                              const std::vector<GarmentTemplate>& templates,
                              const PhotoOptions& o) {
  o.validate("classify_photo");
  require(image.width() > 0 && image.height() > 0, "classify_photo: empty image");
  for (const auto& t : templates) t.validate("classify_photo");
  const int W = image.width(), H = image.height();
  const cv::Mat full(H, W, CV_8UC3, const_cast<Rgb8*>(image.data()));
  cv::Mat img;
  cv::resize(full, img, cv::Size(), o.scale, o.scale, cv::INTER_AREA);
  const int mx = static_cast<int>(o.margin * img.cols), my = static_cast<int>(o.margin * img.rows);
  cv::Mat mask, bgd, fgd;
  {
    const vision::ScopedOpenCvSeed seed(vision::ScopedOpenCvSeed::kGrabCut);
    cv::grabCut(img, mask, cv::Rect(mx, my, img.cols - 2 * mx, img.rows - 2 * my), bgd, fgd,
                o.iterations, cv::GC_INIT_WITH_RECT);
  }
  cv::Mat fg = (mask == cv::GC_FGD) | (mask == cv::GC_PR_FGD);
  cv::resize(fg, fg, cv::Size(W, H), 0, 0, cv::INTER_NEAREST);
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(fg, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  require(!contours.empty(), "classify_photo: GrabCut found no foreground region");
  std::size_t best = 0;
  for (std::size_t k = 1; k < contours.size(); ++k)
    if (cv::contourArea(contours[k]) > cv::contourArea(contours[best])) best = k;
  PhotoDetection out;
  out.mask = BinaryImage(W, H, 0);
  cv::Mat m(H, W, CV_8UC1, out.mask.data());
  cv::drawContours(m, contours, static_cast<int>(best), cv::Scalar(1), cv::FILLED);
  // (u, −v): counterclockwise in a right-handed frame, as the templates (seen from above).
  Polygon2 outline;
  for (const cv::Point& p : contours[best]) outline.emplace_back(p.x, -p.y);
  if (signed_area(outline) < 0) std::reverse(outline.begin(), outline.end());
  out.contour_px = vision::resample_closed(outline, o.spacing_px);
  out.polygon_px =
      vision::corner_polygon(out.contour_px, o.corners, o.refine_corners, 10 * o.spacing_px);
  require(out.polygon_px.size() >= 3, "classify_photo: the outline has ", out.polygon_px.size(),
          " corners (need 3)");
  out.classification = classify_polygon(out.polygon_px, templates);
  out.category = templates[out.classification.best].category;
  return out;
}

double polygon_iou(const Polygon2& a, const Polygon2& b, int width, int height) {
  require(a.size() >= 3 && b.size() >= 3, "polygon_iou: polygons need >= 3 vertices");
  require(width > 0 && height > 0, "polygon_iou: empty grid");
  auto raster = [&](const Polygon2& p) {
    cv::Mat m = cv::Mat::zeros(height, width, CV_8UC1);
    std::vector<cv::Point> q;
    for (const auto& v : p)
      q.emplace_back(static_cast<int>(std::lround(v.x())), static_cast<int>(std::lround(v.y())));
    cv::fillPoly(m, std::vector<std::vector<cv::Point>>{q}, cv::Scalar(1));
    return m;
  };
  const cv::Mat ma = raster(a), mb = raster(b);
  const double inter = cv::countNonZero(ma & mb), uni = cv::countNonZero(ma | mb);
  return uni > 0 ? inter / uni : 0.0;
}

}  // namespace hemline::detect
