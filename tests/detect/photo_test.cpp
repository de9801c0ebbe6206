// Real data: the three CTU spread-garment photos (../shared/data/ctu-spread-garments) — the
// outline polygon against the annotated one (IoU, vertex distances) and the category.
#include "hemline/detect/photo.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/io/image_io.hpp"
#include "test_util.hpp"

using namespace hemline;
using namespace hemline::detect;

namespace {

struct Annotation {
  std::string type, shape;
  Polygon2 outline;  ///< colour-image pixels (x, y)
};

// The few YAML fields used: "type: ...", "shape: ...", and the "poly_c:" list of [x, y].
Annotation read_annotation(const std::filesystem::path& p) {
  std::ifstream in(p);
  EXPECT_TRUE(in.good()) << p;
  Annotation a;
  std::string line;
  bool poly = false;
  while (std::getline(in, line)) {
    if (line.rfind("type:", 0) == 0) a.type = line.substr(6);
    if (line.rfind("shape:", 0) == 0) a.shape = line.substr(7);
    if (line.rfind("poly_c:", 0) == 0) {
      poly = true;
      continue;
    }
    if (poly && line.rfind("- [", 0) == 0) {
      double x = 0, y = 0;
      char c = 0;
      std::stringstream ss(line.substr(3));
      ss >> x >> c >> y;
      a.outline.emplace_back(x, y);
    } else if (poly) {
      poly = false;
    }
  }
  return a;
}

}  // namespace

TEST(ClassifyPhoto, CtuSpreadGarments) {
  HEMLINE_REQUIRE_SHARED_DATA(data);
  const auto dir = data / "ctu-spread-garments";
  if (!std::filesystem::exists(dir)) GTEST_SKIP() << dir << " absent";
  const auto thesis = thesis_templates();
  const auto all = all_templates();
  for (const char* id : {"00023", "01158", "02321"}) {
    const Annotation a = read_annotation(dir / (std::string("cloA") + id + ".yaml"));
    // Matching alone, on the annotated outline (image y flipped: counterclockwise from above).
    Polygon2 annotated;
    for (const auto& v : a.outline) annotated.emplace_back(v.x(), -v.y());
    const Classification ct = classify_polygon(annotated, thesis);
    const Classification ca = classify_polygon(annotated, all);
    std::printf("CTU %s (%s, %s) annotated outline: thesis templates -> %s (", id, a.type.c_str(),
                a.shape.c_str(), thesis[ct.best].category.c_str());
    for (const auto& [n, m] : ct.scores) std::printf(" %s %.2f", n.c_str(), m);
    std::printf(" ); all templates -> %s\n", all[ca.best].category.c_str());
    if (a.type == "pants" && a.shape == "flat") {
      EXPECT_EQ(thesis[ct.best].category, "pants") << id;
    }

    // The whole route from the photo (colour only: the CTU depth is not registered to it).
    const ColorImage img = io::read_color_image(dir / (std::string("cloC") + id + ".png"));
    const PhotoDetection d = classify_photo(img, thesis);
    Polygon2 poly;  // back to image (x, y)
    for (const auto& p : d.polygon_px) poly.emplace_back(p.x(), -p.y());
    const double iou = polygon_iou(poly, a.outline, img.width(), img.height());
    double sum = 0, worst = 0;
    for (const auto& v : a.outline) {
      double near = 1e300;
      for (const auto& q : poly) near = std::min(near, (q - v).norm());
      sum += near;
      worst = std::max(worst, near);
    }
    std::printf(
        "CTU %s photo: polygon %zu vertices (annotated %zu), IoU %.3f, annotated vertex -> "
        "nearest polygon vertex mean %.1f px, max %.1f px; -> %s\n",
        id, poly.size(), a.outline.size(), iou, sum / a.outline.size(), worst, d.category.c_str());
    // Colour-only GrabCut takes in floor planks (the reason for the thesis's hybrid route);
    // this bound only guards against regressions of the measured 0.25–0.47.
    EXPECT_GT(iou, 0.2) << id;
  }
}

TEST(PolygonIou, KnownOverlap) {
  const Polygon2 a{{10, 10}, {50, 10}, {50, 50}, {10, 50}};
  const Polygon2 b{{30, 10}, {70, 10}, {70, 50}, {30, 50}};
  EXPECT_NEAR(polygon_iou(a, a, 100, 100), 1.0, 1e-12);
  EXPECT_NEAR(polygon_iou(a, b, 100, 100), 21.0 * 41 / (61.0 * 41), 0.01);
  EXPECT_INVALID(polygon_iou({{0, 0}, {1, 1}}, a, 10, 10), ">= 3");
}
