// Semantic filter (thesis Table 4.1) on a real 640 x 480 Kinect cloud: (a) one workspace cube,
// (b) that cube + the 123 arm and hand primitives of data/robot/bimanual.urdf, posed so that the
// arms reach into the view. Implementations in one run:
//   serial_reference  the plain loop over points x primitives (the thesis's "not parallelized" row)
//   hemline_1thread   the culled implementation on one core
//   hemline           the culled implementation on all cores (2 here)
//   pcl_cropbox       PCL's CropBox per primitive (on each primitive's oriented bounding box) for
//   the
//                     group map, plus the same DNF logic and compaction
// and the cost of the culled filter for 1 .. 1000 primitives (scaling/N).
#include <filesystem>
#include <random>

#include "hemline/filter/filter.hpp"
#include "hemline/filter/primitive_file.hpp"
#include "hemline/io/pcd.hpp"
#include "hemline/robot/model.hpp"
#include "hemline/sim/synthetic.hpp"
#include "ratio_reporter.hpp"

#ifdef HEMLINE_BENCH_PCL
#include <pcl/filters/crop_box.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#endif

namespace fs = std::filesystem;
using namespace hemline;

namespace {

const char* kConfig = R"(<pointcloudfilter>
  <primitivegroup id="Robot" regex="rh_\w+|ra_\w+|lh_\w+|la_\w+" padding="0.01"/>
  <primitivegroup id="Workspace" regex="workspace"/>
  <remove><group id="Robot" part="inner"/><group id="Workspace" part="outer"/></remove>
</pointcloudfilter>)";

struct Scene {
  OrganizedCloud cloud;
  filter::FilterConfig config;
  std::vector<robot::Primitive> one, many;
};

const Scene& scene() {
  static const Scene s = [] {
    Scene sc;
    std::error_code ec;
    const char* env = std::getenv("HEMLINE_SHARED_DATA");
    const fs::path data = env && *env ? fs::path(env) : fs::path(HEMLINE_DEFAULT_SHARED_DATA);
    const fs::path real = data / "pcl-kinect-scenes" / "milk_cartoon_all_small_clorox.pcd";
    if (fs::is_regular_file(real, ec)) {
      sc.cloud = io::read_pcd(real);
    } else {
      // Synthetic fallback in the camera frame.
      const Camera cam = sim::SyntheticScene::default_camera();
      sc.cloud = sim::SyntheticScene::tabletop(0).render_frame(cam).cloud;
      sc.cloud.transform(cam.X_world_camera().isometry().inverse());
    }
    sc.config = filter::parse_filter_config(kConfig, "bench");
    Eigen::Isometry3d W = Eigen::Isometry3d::Identity();
    W.translation() = Eigen::Vector3d(-0.1, -0.1, 1.2);
    sc.one = {robot::make_box("workspace", W, {1.2, 0.9, 1.0})};
    const auto robot = robot::RobotModel::from_urdf_file(std::string(HEMLINE_SOURCE_DIR) +
                                                         "/data/robot/bimanual.urdf");
    auto q = robot.zero_positions();
    for (const char* a : {"la_", "ra_"}) {
      q[std::string(a) + "j2"] = 0.6;
      q[std::string(a) + "j4"] = 1.2;
    }
    // Robot frame (x forward, z up) into the camera frame (z forward, y down).
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() << 0, -1, 0, 0, 0, -1, 1, 0, 0;  // columns: robot x → cam z, y → cam −x, z → cam −y
    X.translation() = Eigen::Vector3d(0, 0.6, 0.3);
    sc.many = sc.one;
    for (const auto& p : robot.collision_primitives(q, X))
      if (p.description.rfind("base", 0) != 0) sc.many.push_back(p);
    return sc;
  }();
  return s;
}

// Workspace + n small robot-named primitives scattered over the view.
std::vector<robot::Primitive> scattered(int n) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> X(-0.7, 0.5), Y(-0.5, 0.2), Z(0.6, 1.8), R(0.02, 0.05);
  std::vector<robot::Primitive> ps = scene().one;
  for (int i = 0; i < n - 1; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(R(rng) * 60, Eigen::Vector3d(X(rng), Y(rng), 1).normalized())
                     .toRotationMatrix();
    T.translation() = Eigen::Vector3d(X(rng), Y(rng), Z(rng));
    ps.push_back(
        i % 2 ? robot::make_box(to_message("ra_b", i), T, Eigen::Vector3d::Constant(2 * R(rng)))
              : robot::make_capsule(to_message("rh_c", i), T, R(rng), 2 * R(rng)));
  }
  return ps;
}

template <class Fn>
void run(benchmark::State& state, const std::vector<robot::Primitive>& prims, Fn&& fn) {
  std::size_t out = 0;
  for (auto _ : state) {
    state.PauseTiming();
    OrganizedCloud c = scene().cloud;
    state.ResumeTiming();
    out = fn(c, prims);
    benchmark::DoNotOptimize(c.xyz().data());
  }
  state.counters["primitives"] = static_cast<double>(prims.size());
  state.counters["kept"] = static_cast<double>(out);
}

std::size_t reference(OrganizedCloud& c, const std::vector<robot::Primitive>& p) {
  return filter::apply_filter_reference(scene().config, p, c).output_points;
}
std::size_t culled1(OrganizedCloud& c, const std::vector<robot::Primitive>& p) {
  return filter::apply_filter(scene().config, p, c, nullptr, {1}).output_points;
}
std::size_t culled(OrganizedCloud& c, const std::vector<robot::Primitive>& p) {
  return filter::apply_filter(scene().config, p, c).output_points;
}

#ifdef HEMLINE_BENCH_PCL
// PCL CropBox per primitive (oriented bounding box) → group map → the same DNF logic and removal.
std::size_t pcl_cropbox(const std::vector<robot::Primitive>& prims) {
  static const pcl::PointCloud<pcl::PointXYZ>::Ptr cloud = [] {
    auto c = std::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
    const auto& s = scene().cloud;
    c->width = static_cast<std::uint32_t>(s.width());
    c->height = static_cast<std::uint32_t>(s.height());
    c->is_dense = false;
    c->points.resize(s.size());
    for (std::size_t i = 0; i < s.size(); ++i)
      c->points[i] = pcl::PointXYZ(s.xyz()[i].x(), s.xyz()[i].y(), s.xyz()[i].z());
    return c;
  }();
  const auto& cfg = scene().config;
  const auto ga = filter::assign_groups(cfg, prims);
  std::vector<std::uint8_t> groups(cloud->size(), 0);
  for (std::size_t k = 0; k < prims.size(); ++k) {
    if (ga.group_of[k] < 0) continue;
    const auto& p = prims[k];
    const double pad = cfg.groups[static_cast<std::size_t>(ga.group_of[k])].padding_m;
    pcl::CropBox<pcl::PointXYZ> box;
    box.setInputCloud(cloud);
    const Eigen::Vector3f h = (0.5 * p.extents + Eigen::Vector3d::Constant(pad)).cast<float>();
    box.setMin(Eigen::Vector4f(-h.x(), -h.y(), -h.z(), 1));
    box.setMax(Eigen::Vector4f(h.x(), h.y(), h.z(), 1));
    box.setTransform(p.X_world_primitive.inverse(Eigen::Isometry).cast<float>());
    pcl::Indices inside;
    box.filter(inside);
    for (auto i : inside)
      groups[static_cast<std::size_t>(i)] |= static_cast<std::uint8_t>(1u << ga.group_of[k]);
  }
  pcl::PointCloud<pcl::PointXYZ> out;
  out.reserve(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const bool robot = groups[i] & 1, workspace = groups[i] & 2;
    if (!(robot || !workspace)) out.push_back(cloud->points[i]);
  }
  return out.size();
}
#endif

void register_all() {
  struct Case {
    const char* name;
    const std::vector<robot::Primitive>* prims;
  };
  static const Case cases[] = {{"table41a_1prim", &scene().one},
                               {"table41b_124prim", &scene().many}};
  for (const auto& c : cases) {
    const auto* p = c.prims;
    auto add = [&](const char* impl, auto fn) {
      benchmark::RegisterBenchmark((std::string(c.name) + "/" + impl).c_str(),
                                   [p, fn](benchmark::State& s) { run(s, *p, fn); })
          ->Unit(benchmark::kMillisecond)
          ->Repetitions(9)
          ->ReportAggregatesOnly(true);
    };
    add("serial_reference", reference);
    add("hemline_1thread", culled1);
    add("hemline", culled);
#ifdef HEMLINE_BENCH_PCL
    benchmark::RegisterBenchmark((std::string(c.name) + "/pcl_cropbox").c_str(),
                                 [p](benchmark::State& s) {
                                   std::size_t out = 0;
                                   for (auto _ : s) out = pcl_cropbox(*p);
                                   s.counters["kept"] = static_cast<double>(out);
                                 })
        ->Unit(benchmark::kMillisecond)
        ->Repetitions(9)
        ->ReportAggregatesOnly(true);
#endif
  }
  static std::vector<std::vector<robot::Primitive>> sweeps;
  for (int n : {1, 10, 100, 1000}) sweeps.push_back(scattered(n));
  for (const auto& s : sweeps) {
    const auto* p = &s;
    benchmark::RegisterBenchmark(to_message("scaling_", p->size(), "/hemline").c_str(),
                                 [p](benchmark::State& st) { run(st, *p, culled); })
        ->Unit(benchmark::kMillisecond)
        ->Repetitions(9)
        ->ReportAggregatesOnly(true);
  }
}

}  // namespace

int main(int argc, char** argv) {
  register_all();
  return bench::run_with_ratios(argc, argv);
}
