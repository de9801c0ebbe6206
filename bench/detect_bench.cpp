// Spread-garment detection speed on a simulated 640 × 480 Kinect frame (pants, multicoloured
// table), 2 threads:
//   detect_spread/hemline     the whole detector (segmentation, outline, matching, openings);
//                             the per-step times are counters (ms)
//   grabcut/hemline           hemline's hybrid segmentation: GrabCut on the box around the depth
//                             pre-segmentation, only a 4 px band left open, 1 iteration
//   grabcut/opencv            OpenCV's GrabCut on the full frame, 1 iteration, initialised with
//                             the same depth pre-segmentation (the thesis's use)
//   grabcut_half/hemline      hemline's at half resolution
//   turning/hemline           exact turning-function match (m·n critical shifts)
//   turning/brute             the same on a grid of 2000 shifts (still only an upper bound)
// The segmentations' accuracy against the simulator's garment mask is printed once (IoU).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "hemline/detect/spread.hpp"
#include "hemline/task/spread_study.hpp"
#include "ratio_reporter.hpp"

namespace {

using namespace hemline;

const sim::KinectCapture& capture() {
  static const sim::KinectCapture c = [] {
    for (const auto& s : task::spread_test_set())
      if (s.id == "pants-size1-pose1-multicoloured") {
        sim::Workcell w(s.scene, 1);
        sim::KinectCapture k;
        w.capture(5, k);
        return k;
      }
    throw std::runtime_error("scene missing");
  }();
  return c;
}

std::uint32_t garment_id() {
  std::uint32_t id = 0;
  for (std::uint32_t v : capture().truth.object_id.pixels()) id = std::max(id, v);
  return id;  // the garment is the last object of the scene
}

double iou(const BinaryImage& m) {
  const std::uint32_t g = garment_id();
  double inter = 0, uni = 0;
  for (std::size_t i = 0; i < m.size(); ++i) {
    const bool a = m.pixels()[i] != 0, b = capture().truth.object_id.pixels()[i] == g;
    inter += a && b;
    uni += a || b;
  }
  return inter / uni;
}

vision::HybridSegmentationOptions seg(int band, double scale) {
  vision::HybridSegmentationOptions o;
  o.band_px = band;
  o.scale = scale;
  return o;
}

void detect_full(benchmark::State& state) {
  detect::SpreadDetectorOptions o;
  o.table = vision::Plane{};
  o.templates = detect::thesis_templates();
  detect::SpreadDetection d;
  for (auto _ : state) {
    d = detect::detect_spread(capture().frame, o);
    benchmark::DoNotOptimize(d);
  }
  state.counters["segmentation_ms"] = d.segmentation_ms;
  state.counters["outline_ms"] = d.outline_ms;
  state.counters["matching_ms"] = d.matching_ms;
  state.counters["openings_ms"] = d.openings_ms;
}

void grabcut_hemline(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(
        vision::segment_above_plane(capture().frame, vision::Plane{}, seg(4, 1.0)));
}

void grabcut_half(benchmark::State& state) {
  for (auto _ : state)
    benchmark::DoNotOptimize(
        vision::segment_above_plane(capture().frame, vision::Plane{}, seg(4, 0.5)));
}

BinaryImage opencv_full() {
  const Frame& f = capture().frame;
  const BinaryImage pre = vision::segment_above_plane(f, vision::Plane{}, seg(0, 1.0)).depth_mask;
  const int W = f.color.width(), H = f.color.height();
  cv::Mat img(H, W, CV_8UC3, const_cast<Rgb8*>(f.color.data()));
  cv::Mat mask(H, W, CV_8UC1);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u)
      mask.at<std::uint8_t>(v, u) = pre(u, v) ? cv::GC_PR_FGD : cv::GC_PR_BGD;
  cv::Mat bgd, fgd;
  cv::grabCut(img, mask, cv::Rect(), bgd, fgd, 1, cv::GC_INIT_WITH_MASK);
  BinaryImage out(W, H, 0);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const auto l = mask.at<std::uint8_t>(v, u);
      out(u, v) = l == cv::GC_FGD || l == cv::GC_PR_FGD;
    }
  return out;
}

void grabcut_opencv(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(opencv_full());
}

const detect::Polygon2& polygon() {
  static const detect::Polygon2 p = [] {
    detect::SpreadDetectorOptions o;
    o.table = vision::Plane{};
    return detect::detect_spread(capture().frame, o).polygon;
  }();
  return p;
}

void turning_exact(benchmark::State& state) {
  const auto x = detect::turning_function(polygon());
  const auto y = detect::turning_function(detect::thesis_templates()[2].polygon);
  for (auto _ : state) benchmark::DoNotOptimize(detect::match_turning(x, y));
  state.counters["vertices"] = static_cast<double>(x.size());
}

void turning_brute(benchmark::State& state) {
  const auto x = detect::turning_function(polygon());
  const auto y = detect::turning_function(detect::thesis_templates()[2].polygon);
  for (auto _ : state) benchmark::DoNotOptimize(detect::match_turning_grid(x, y, 2000));
}

}  // namespace

BENCHMARK(detect_full)
    ->Name("detect_spread/hemline")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(grabcut_hemline)
    ->Name("grabcut/hemline")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(grabcut_opencv)
    ->Name("grabcut/opencv")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(grabcut_half)
    ->Name("grabcut_half/hemline")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(turning_exact)
    ->Name("turning/hemline")
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);
BENCHMARK(turning_brute)
    ->Name("turning/brute")
    ->Unit(benchmark::kMicrosecond)
    ->Repetitions(5)
    ->ReportAggregatesOnly(true);

int main(int argc, char** argv) {
  const auto exact =
      detect::match_turning(detect::turning_function(polygon()),
                            detect::turning_function(detect::thesis_templates()[2].polygon));
  const auto grid = detect::match_turning_grid(
      detect::turning_function(polygon()),
      detect::turning_function(detect::thesis_templates()[2].polygon), 2000);
  std::printf(
      "segmentation IoU vs the simulator's garment mask: depth only %.4f, hemline band "
      "%.4f, hemline half %.4f, OpenCV full frame %.4f\n",
      iou(vision::segment_above_plane(capture().frame, vision::Plane{}, seg(4, 1.0)).depth_mask),
      iou(vision::segment_above_plane(capture().frame, vision::Plane{}, seg(4, 1.0)).mask),
      iou(vision::segment_above_plane(capture().frame, vision::Plane{}, seg(4, 0.5)).mask),
      iou(opencv_full()));
  std::printf("turning distance: exact %.6f, grid of 2000 shifts %.6f\n", exact.distance,
              grid.distance);
  return hemline::bench::run_with_ratios(argc, argv);
}
