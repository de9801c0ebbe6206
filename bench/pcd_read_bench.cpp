// Reading a 640 x 480 binary_compressed PCD (x y z rgb(a)): hemline::io::read_pcd side by side with
// PCL's pcl::io::loadPCDFile in one process, on the same file (page cache warm).
// Input: the real Kinect frame from ../shared/data if present, else a synthetic scene written once.
#include <filesystem>

#include "hemline/io/pcd.hpp"
#include "hemline/sim/synthetic.hpp"
#include "ratio_reporter.hpp"

#ifdef HEMLINE_BENCH_PCL
#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>
#endif

namespace fs = std::filesystem;

namespace {

fs::path input_file() {
  static const fs::path p = [] {
    std::error_code ec;
    const char* env = std::getenv("HEMLINE_SHARED_DATA");
    const fs::path data = env && *env ? fs::path(env) : fs::path(HEMLINE_DEFAULT_SHARED_DATA);
    const fs::path real = data / "pcl-grabber-sequence" / "frame_20121214T142255.814212.pcd";
    if (fs::is_regular_file(real, ec)) return real;
    const fs::path syn = fs::temp_directory_path() / "hemline_bench_synthetic.pcd";
    const auto scene = hemline::sim::SyntheticScene::tabletop(0);
    hemline::io::write_pcd(
        syn, scene.render_frame(hemline::sim::SyntheticScene::default_camera()).cloud);
    return syn;
  }();
  return p;
}

void BM_hemline(benchmark::State& state) {
  const fs::path p = input_file();
  std::size_t valid = 0;
  for (auto _ : state) {
    const hemline::OrganizedCloud c = hemline::io::read_pcd(p);
    valid = c.size();
    benchmark::DoNotOptimize(c.xyz().data());
  }
  state.counters["points"] = static_cast<double>(valid);
  state.SetLabel(p.filename().string());
}
BENCHMARK(BM_hemline)
    ->Name("pcd_read/hemline")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(15)
    ->ReportAggregatesOnly(true);

#ifdef HEMLINE_BENCH_PCL
void BM_pcl(benchmark::State& state) {
  const fs::path p = input_file();
  for (auto _ : state) {
    pcl::PointCloud<pcl::PointXYZRGBA> c;
    if (pcl::io::loadPCDFile(p.string(), c) != 0) state.SkipWithError("PCL failed to read");
    benchmark::DoNotOptimize(c.points.data());
  }
}
BENCHMARK(BM_pcl)
    ->Name("pcd_read/pcl")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(15)
    ->ReportAggregatesOnly(true);
#endif

}  // namespace

int main(int argc, char** argv) {
  return hemline::bench::run_with_ratios(argc, argv);
}
