// Classification of a spread garment from a colour photo alone (no registered depth), for
// recordings such as the CTU spread-garment images: GrabCut initialised with the image minus a
// border margin, the largest region's outline in pixels, CSS corners, turning-function
// matching. Assumes a view from (roughly) straight above, so that the image is parallel to the
// floor up to scale (the depth route of spread.hpp needs no such assumption).
#pragma once

#include <vector>

#include "hemline/core/image.hpp"
#include "hemline/detect/spread.hpp"

namespace hemline::detect {

struct PhotoOptions {
  double margin = 0.03;     ///< GrabCut's initial rectangle: the image minus this fraction per side
  double scale = 0.5;       ///< GrabCut image scale in (0, 1]
  int iterations = 3;       ///< GrabCut iterations
  double spacing_px = 4.0;  ///< outline resampling (full-resolution pixels)
  vision::CssOptions corners;
  bool refine_corners = true;
  void validate(const std::string& who) const;
};

struct PhotoDetection {
  BinaryImage mask;                 ///< 1 = garment (largest GrabCut region)
  Polygon2 contour_px, polygon_px;  ///< outline and its corners, counterclockwise in (u, −v)
  Classification classification;
  std::string category;  ///< best template
};

/// @throws InvalidArgument for an empty image, invalid options or templates, or no region.
PhotoDetection classify_photo(const ColorImage& image,
                              const std::vector<GarmentTemplate>& templates,
                              const PhotoOptions& options = {});

/// Intersection over union of two polygons (pixel coordinates) rasterised on a width × height
/// grid. @throws InvalidArgument for polygons with < 3 vertices or an empty grid.
double polygon_iou(const Polygon2& a, const Polygon2& b, int width, int height);

}  // namespace hemline::detect
