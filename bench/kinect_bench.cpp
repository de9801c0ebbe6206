// Virtual Kinect speed on a ~20k-triangle workcell scene (table, head, knit cap, candy),
// 640 × 480, 2 threads:
//   kinect_frame/hemline   one full capture: render (depth, colour, labels), projector
//                          shadow map, noise, quantisation, dropout, cloud — the ≥ 100 frames/s
//                          target of the workcell issue;
//   render_full/hemline    the camera render of that capture alone (the rest is the projector's
//                          depth, the shadow test and the noise/cloud pass);
//   depth_static/*         visibility only: hemline's rasteriser vs Embree 3 ray casting (one
//                          primary ray per pixel, BVH built once) — Embree is an optional peer
//                          (libembree-dev, scripts/install-deps.sh --bench);
//   depth_dynamic/*        the same with the geometry changing every frame (cloth): Embree
//                          rebuilds its BVH per frame, the rasteriser needs no acceleration
//                          structure.
#include <benchmark/benchmark.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "hemline/sim/garment.hpp"
#include "hemline/sim/kinect.hpp"
#include "ratio_reporter.hpp"

#ifdef HEMLINE_BENCH_EMBREE
#include <embree3/rtcore.h>
#endif

namespace {

using namespace hemline;
using namespace hemline::sim;

RenderScene workcell_scene() {
  RenderScene s;
  Texture cloth;
  cloth.kind = TextureKind::Patches;
  s.meshes.push_back(render_mesh(
      shape_mesh(BoxShape{Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.02)), {0.6, 0.5, 0.02}}),
      "table", 1, cloth));
  s.meshes.push_back(render_mesh(
      shape_mesh(EllipsoidShape{{0.0, 0.1, 0.12}, Eigen::Matrix3d::Identity(), {0.075, 0.09, 0.1}},
                 80),
      "head", 2));
  GarmentOptions o;
  o.spacing = 0.0075;
  TriangleMesh cap = make_garment(GarmentKind::KnitCap, o).mesh;
  for (auto& v : cap.vertices)
    v = Eigen::Vector3d(v.x() - 0.2, v.z() * 0.2 - 0.1, 0.005 + v.y() * 0.02);
  s.meshes.push_back(render_mesh(cap, "cap", 3));
  for (int i = 0; i < 20; ++i)
    s.meshes.push_back(render_mesh(
        shape_mesh(SphereShape{{0.25 + 0.03 * (i % 5), -0.15 + 0.03 * (i / 5), 0.015}, 0.012}, 24),
        "candy", 4));
  return s;
}

const Pose& kinect_pose() {
  static const Pose X = VirtualKinect::looking_at({0, 0, 0}, 1.1, 45, 0);
  return X;
}

void kinect_frame(benchmark::State& state) {
  const RenderScene scene = workcell_scene();
  KinectSettings s;
  s.threads = 2;
  const VirtualKinect k(kinect_pose(), s);
  std::uint64_t seed = 0;
  int valid = 0;
  KinectCapture c;  // reused from frame to frame, as in a recording loop
  for (auto _ : state) {
    k.capture(scene, ++seed, c);
    benchmark::DoNotOptimize(c);
  }
  valid = static_cast<int>(std::count_if(c.raw.pixels().begin(), c.raw.pixels().end(),
                                         [](std::uint16_t r) { return r != 2047; }));
  state.counters["triangles"] = static_cast<double>(scene.triangle_count());
  state.counters["valid_pixels"] = valid;
}

void depth_hemline(benchmark::State& state) {
  const RenderScene scene = workcell_scene();
  const Camera cam(Intrinsics::from_fov(640, 480, 57, 43), kinect_pose());
  for (auto _ : state) benchmark::DoNotOptimize(render_depth(scene, cam, 2));
  state.counters["triangles"] = static_cast<double>(scene.triangle_count());
}

// The camera render alone (depth, normal, incidence, colour, labels), into a reused result (the
// capture leaves the normals out).
void render_hemline(benchmark::State& state) {
  const RenderScene scene = workcell_scene();
  const Camera cam(Intrinsics::from_fov(640, 480, 57, 43), kinect_pose());
  RenderResult r;
  for (auto _ : state) {
    render(scene, cam, r, 2);
    benchmark::DoNotOptimize(r);
  }
}

#ifdef HEMLINE_BENCH_EMBREE
struct EmbreeScene {
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = nullptr;
  std::vector<RTCGeometry> geoms;
  explicit EmbreeScene(const RenderScene& s) {
    scene = rtcNewScene(device);
    for (const auto& m : s.meshes) {
      RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size()));
      for (std::size_t i = 0; i < m.vertices.size(); ++i)
        for (int k = 0; k < 3; ++k) v[3 * i + k] = m.vertices[i][k];
      auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
      for (std::size_t i = 0; i < m.triangles.size(); ++i)
        for (int k = 0; k < 3; ++k) t[3 * i + k] = static_cast<unsigned>(m.triangles[i][k]);
      rtcCommitGeometry(g);
      rtcAttachGeometry(scene, g);
      geoms.push_back(g);
    }
    rtcCommitScene(scene);
  }
  void touch() {  // the cloth moved: update the buffers and rebuild
    for (RTCGeometry g : geoms)
      rtcUpdateGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0), rtcCommitGeometry(g);
    rtcCommitScene(scene);
  }
  ~EmbreeScene() {
    for (RTCGeometry g : geoms) rtcReleaseGeometry(g);
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
};

DepthImage embree_depth(const EmbreeScene& e, const Camera& cam) {
  const Intrinsics& K = cam.intrinsics();
  const Eigen::Matrix3d R = cam.X_world_camera().rotation();
  const Eigen::Vector3d o = cam.X_world_camera().translation();
  DepthImage d(K.width, K.height, std::nanf(""));
#pragma omp parallel for schedule(static) num_threads(2)
  for (int v = 0; v < K.height; ++v) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (int u = 0; u < K.width; ++u) {
      const Eigen::Vector3d dir = R * Eigen::Vector3d((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1);
      RTCRayHit rh{};
      rh.ray.org_x = float(o.x()), rh.ray.org_y = float(o.y()), rh.ray.org_z = float(o.z());
      rh.ray.dir_x = float(dir.x()), rh.ray.dir_y = float(dir.y()), rh.ray.dir_z = float(dir.z());
      rh.ray.tnear = 0.02f;
      rh.ray.tfar = INFINITY;
      rh.ray.mask = ~0U;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(e.scene, &ctx, &rh);
      if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) d(u, v) = rh.ray.tfar;  // along dir (z = 1)
    }
  }
  return d;
}

void depth_embree(benchmark::State& state) {
  const RenderScene scene = workcell_scene();
  const Camera cam(Intrinsics::from_fov(640, 480, 57, 43), kinect_pose());
  EmbreeScene e(scene);
  for (auto _ : state) benchmark::DoNotOptimize(embree_depth(e, cam));
}

void depth_embree_rebuild(benchmark::State& state) {
  const RenderScene scene = workcell_scene();
  const Camera cam(Intrinsics::from_fov(640, 480, 57, 43), kinect_pose());
  EmbreeScene e(scene);
  for (auto _ : state) {
    e.touch();
    benchmark::DoNotOptimize(embree_depth(e, cam));
  }
}

// Both see the same depths (a check, printed once).
void check_agreement() {
  const RenderScene scene = workcell_scene();
  const Camera cam(Intrinsics::from_fov(640, 480, 57, 43), kinect_pose());
  EmbreeScene e(scene);
  const DepthImage a = render_depth(scene, cam, 2), b = embree_depth(e, cam);
  int both = 0, close = 0, differ = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const bool fa = std::isfinite(a.pixels()[i]), fb = std::isfinite(b.pixels()[i]);
    if (fa && fb) {
      ++both;
      close += std::abs(a.pixels()[i] - b.pixels()[i]) < 1e-3;
    } else if (fa != fb) {
      ++differ;
    }
  }
  std::printf("agreement with Embree: %d pixels seen by both, %.4f%% within 1 mm, %d seen by one\n",
              both, 100.0 * close / both, differ);
}
#endif

}  // namespace

BENCHMARK(kinect_frame)
    ->Name("kinect_frame/hemline")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);
BENCHMARK(render_hemline)
    ->Name("render_full/hemline")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);
BENCHMARK(depth_hemline)
    ->Name("depth_static/hemline")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);
BENCHMARK(depth_hemline)
    ->Name("depth_dynamic/hemline")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);
#ifdef HEMLINE_BENCH_EMBREE
BENCHMARK(depth_embree)
    ->Name("depth_static/embree")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);
BENCHMARK(depth_embree_rebuild)
    ->Name("depth_dynamic/embree")
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(9)
    ->ReportAggregatesOnly(true);
#endif

int main(int argc, char** argv) {
#ifdef HEMLINE_BENCH_EMBREE
  check_agreement();
#else
  std::printf("Embree not found: no peer (scripts/install-deps.sh --bench)\n");
#endif
  return hemline::bench::run_with_ratios(argc, argv);
}
