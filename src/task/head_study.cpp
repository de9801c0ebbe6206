#include "hemline/task/head_study.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/io/obj.hpp"
#include "hemline/sim/workcell.hpp"
#include "json_fields.hpp"
#include "stats.hpp"

namespace hemline::task {

namespace {

using nlohmann::json;
namespace fs = std::filesystem;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180;

struct Placed {
  TriangleMesh mesh;  // world frame
  Eigen::Vector3d nose;
  double yaw = 0;  // the face looks along (cos yaw, sin yaw, 0)
};

HeadSummary::Stat stat(const std::vector<double>& v) {
  return {mean_of(v), sd_of(v), static_cast<int>(v.size())};
}

json to_json(const HeadSummary::Stat& s) {
  auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
  return {{"mean", num(s.mean)}, {"sd", num(s.sd)}, {"n", s.n}};
}

}  // namespace

std::vector<std::string> head_model_names() {
  return {"lee_perry_smith", "assistive_female", "assistive_male"};
}

HeadModel head_model(const std::string& name, const fs::path& shared) {
  auto file = [&](const std::string& rel) {
    return shared.empty() ? sim::resolve_scene_path("shared:" + rel, {}) : shared / rel;
  };
  if (name == "lee_perry_smith")
    return {name, file("head-scan-leeperrysmith/LeePerrySmith.obj"), 0.0495, 0.13};
  if (name == "assistive_female")
    return {
        name,
        file("assistive-gym-gown-heads/BaseHeadMeshes_v5_female_cropped_reduced_compressed.obj"),
        1.0};
  if (name == "assistive_male")
    return {name,
            file("assistive-gym-gown-heads/BaseHeadMeshes_v5_male_cropped_reduced_compressed.obj"),
            1.0};
  fail("head_model: unknown head '", name,
       "'; allowed: lee_perry_smith, assistive_female, assistive_male");
}

TriangleMesh load_head_mesh(const HeadModel& model) {
  require(fs::exists(model.file), "head '", model.name, "': ", model.file.string(),
          " does not exist (the shared data folder: set HEMLINE_SHARED_DATA or place "
          "../shared/data)");
  TriangleMesh m = io::read_obj(model.file);
  require(!m.vertices.empty() && !m.triangles.empty(), "head '", model.name,
          "': ", model.file.string(), " holds no triangles");
  // Model axes (x lateral, y up, z front) → world (y, z, x): z up, the face towards +x.
  Eigen::Matrix3d M;
  M.col(0) = Eigen::Vector3d::UnitY();
  M.col(1) = Eigen::Vector3d::UnitZ();
  M.col(2) = Eigen::Vector3d::UnitX();
  for (auto& v : m.vertices) v = model.scale * (M * v);
  const Eigen::AlignedBox3d b = m.bounds();
  const Eigen::Vector3d anchor(b.center().x(), b.center().y(), b.min().z());
  for (auto& v : m.vertices) v -= anchor;
  m.normals.clear();
  return m;
}

void HeadStudyOptions::validate() const {
  const char* w = "HeadStudyOptions";
  require(!heads.empty(), w, ": no heads");
  for (const auto& h : heads) (void)head_model(h);
  for (std::size_t i = 0; i < heads.size(); ++i)
    for (std::size_t j = i + 1; j < heads.size(); ++j)
      require(heads[i] != heads[j], w, ": head '", heads[i], "' given twice");
  require(placements >= 1, w, ": placements = ", placements, " must be >= 1");
  require(std::isfinite(position_range_m) && position_range_m >= 0 && position_range_m <= 0.3, w,
          ": position_range_m = ", position_range_m, " must lie in [0, 0.3]");
  require(std::isfinite(yaw_range_deg) && yaw_range_deg >= 0 && yaw_range_deg <= 90, w,
          ": yaw_range_deg = ", yaw_range_deg, " must lie in [0, 90]");
  require(std::isfinite(camera_distance_m) && camera_distance_m >= 0.6 && camera_distance_m <= 3.5,
          w, ": camera_distance_m = ", camera_distance_m,
          " must lie in [0.6, 3.5] (the Kinect sees 0.5-4 m)");
  require(views == 1 || views == 2, w, ": views = ", views, " must be 1 or 2");
  require(std::isfinite(second_azimuth_deg), w, ": second_azimuth_deg is not finite");
  require(std::isfinite(camera_elevation_deg) && camera_elevation_deg > -89 &&
              camera_elevation_deg < 89,
          w, ": camera_elevation_deg = ", camera_elevation_deg, " must lie in (-89, 89)");
  fit.validate();
}

std::string to_json(const HeadStudyOptions& o) {
  return json{{"heads", o.heads},
              {"placements", o.placements},
              {"first_seed", o.first_seed},
              {"position_range_m", o.position_range_m},
              {"yaw_range_deg", o.yaw_range_deg},
              {"camera_distance_m", o.camera_distance_m},
              {"camera_elevation_deg", o.camera_elevation_deg},
              {"views", o.views},
              {"second_azimuth_deg", o.second_azimuth_deg},
              {"fit", fields::to_value(o.fit)}}
      .dump();
}

HeadView head_view(const HeadStudyOptions& o, const std::string& head_name, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double x = o.position_range_m * U(rng);
  const double y = o.position_range_m * U(rng);
  const double yaw = o.yaw_range_deg * kDeg * U(rng);
  return head_view(o, head_name, x, y, yaw, seed);
}

HeadView head_view(const HeadStudyOptions& o, const std::string& head_name, double x_m, double y_m,
                   double yaw, std::uint64_t seed) {
  o.validate();
  require(std::isfinite(x_m) && std::isfinite(y_m) && std::isfinite(yaw),
          "head_view: the placement (", x_m, ", ", y_m, ", ", yaw, ") must be finite");
  const HeadModel model = head_model(head_name, o.shared_data);
  HeadView view;
  view.mesh = load_head_mesh(model);
  // The nose tip: the frontmost vertex before placing.
  Eigen::Vector3d nose = view.mesh.vertices.front();
  for (const auto& v : view.mesh.vertices)
    if (v.x() > nose.x()) nose = v;
  view.x_m = x_m;
  view.y_m = y_m;
  view.yaw = yaw;
  const Eigen::Isometry3d X = Eigen::Translation3d(view.x_m, view.y_m, 0) *
                              Eigen::AngleAxisd(view.yaw, Eigen::Vector3d::UnitZ());
  for (auto& v : view.mesh.vertices) v = X * v;
  view.nose = X * nose;

  sim::SceneDescription scene;
  scene.robot = false;
  scene.garments.clear();
  scene.objects.clear();
  scene.candy.count = 0;
  scene.kinect_target = Eigen::Vector3d(0, 0, view.mesh.bounds().max().z() - 0.1);
  scene.kinect_distance = o.camera_distance_m;
  scene.kinect_elevation_deg = o.camera_elevation_deg;
  scene.kinect_azimuth_deg = 0;
  sim::SceneObject obj;
  obj.name = "head";
  obj.type = "mesh";
  obj.texture = sim::Texture::solid({225, 220, 210});  // styrofoam
  obj.shapes.push_back(sim::MeshShape{std::make_shared<const sim::MeshCollider>(view.mesh)});
  scene.objects.push_back(std::move(obj));
  scene.source = "head study: " + head_name;
  const sim::Workcell cell(scene, seed);
  sim::KinectCapture cap;
  cell.capture(seed, cap);
  const Eigen::Vector3d viewpoint = cell.kinect().camera().X_world_camera().translation();
  view.viewpoint = viewpoint;

  const auto t0 = std::chrono::steady_clock::now();
  const Eigen::AlignedBox3d box(Eigen::Vector3d(-0.3, -0.3, model.region_z_min_m),
                                Eigen::Vector3d(0.3, 0.3, 0.7));
  if (o.views == 1) {
    const head::HeadRegion region = head::head_region(cap.frame.cloud, box, o.fit.region_link_m);
    view.fit = head::fit_head(region, viewpoint, o.fit);
    view.points = region.points;
  } else {
    // A second Kinect (its own noise seed) at another azimuth: the landmarks from the first
    // view, the optimisation over both (fit_head's other_views).
    sim::KinectSettings ks = scene.kinect;
    const sim::VirtualKinect second(
        sim::VirtualKinect::looking_at(scene.kinect_target, o.camera_distance_m,
                                       o.camera_elevation_deg, o.second_azimuth_deg),
        ks);
    sim::KinectCapture cap2;
    second.capture(cell.render_scene(), seed + 0x5eed, cap2);
    const head::HeadRegion region = head::head_region(cap.frame.cloud, box, o.fit.region_link_m);
    const auto more = head::head_region(cap2.frame.cloud, box, o.fit.region_link_m).points;
    view.fit = head::fit_head(region, viewpoint, o.fit, more);
    view.points = region.points;
    view.points.insert(view.points.end(), more.begin(), more.end());
  }
  view.total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return view;
}

std::string to_json(const head::HeadFitOptions& o) {
  return fields::fields_to_json(o);
}

void apply_json(head::HeadFitOptions& o, const std::string& text, const std::string& source) {
  head::HeadFitOptions out = o;
  fields::fields_from_json(out, text, source);
  try {
    out.validate();
  } catch (const InvalidArgument& e) {
    fail(source, ": ", e.what());
  }
  o = out;
}

std::string run_head_trial(const HeadStudyOptions& o, const std::string& head_name,
                           std::uint64_t seed) {
  const HeadView view = head_view(o, head_name, seed);
  const head::HeadFit& f = view.fit;
  const TriangleMesh& mesh = view.mesh;
  const Eigen::Vector3d& nose = view.nose;
  const double x = view.x_m, y = view.y_m, yaw = view.yaw, total_ms = view.total_ms;
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json r;
  r["head"] = head_name;
  r["seed"] = seed;
  r["placement"] = {{"x_m", x}, {"y_m", y}, {"yaw_deg", yaw / kDeg}};
  r["status"] = std::string(head::to_string(f.status));
  r["reason"] = f.reason;
  r["ok"] = f.ok();
  r["points"] = f.points;
  r["upper_points"] = f.upper_points;
  r["ncc"] = f.ncc;
  r["symmetry_mm"] = 1000 * f.symmetry_m;
  r["nose_error_mm"] = f.nose.allFinite() ? json(1000 * (f.nose - nose).norm()) : json(nullptr);
  if (f.ok()) {
    const head::Ellipsoid& e = f.ellipsoid;
    r["a_mm"] = 1000 * e.a;
    r["b_mm"] = 1000 * e.b;
    r["c_mm"] = 1000 * e.c;
    r["alpha_deg"] = std::asin(std::clamp(e.v().z(), -1.0, 1.0)) / kDeg;  // v's elevation
    r["center_m"] = {e.center.x(), e.center.y(), e.center.z()};
    r["axes"] = {{e.u().x(), e.u().y(), e.u().z()},
                 {e.v().x(), e.v().y(), e.v().z()},
                 {e.w().x(), e.w().y(), e.w().z()}};
    const double facing = std::atan2(e.v().y(), e.v().x());
    r["yaw_error_deg"] = std::remainder(facing - yaw, 2 * kPi) / kDeg;
    r["rmsd_visible_mm"] = 1000 * f.rmsd_m;
    r["rmsd_mesh_mm"] = num(1000 * head::rmsd(head::upper_points(mesh.vertices, e), e));
    r["confidence"] = f.confidence;
    json curve = json::array();
    for (double v : f.rmsd_per_generation) curve.push_back(1000 * v);
    r["rmsd_per_generation_mm"] = curve;
  }
  r["ms"] = {{"symmetry", f.symmetry_ms},
             {"nose", f.nose_ms},
             {"alpha", f.alpha_ms},
             {"cmaes", f.cmaes_ms},
             {"total", total_ms}};
  return r.dump();
}

StudyRun run_head_study(const HeadStudyOptions& o) {
  o.validate();
  for (const auto& h : o.heads) (void)load_head_mesh(head_model(h, o.shared_data));  // one error
  if (!o.run.dir.empty()) fs::create_directories(o.run.dir);
  Study study;
  study.name = "head fit";
  study.settings = to_json(o);
  for (std::size_t h = 0; h < o.heads.size(); ++h)
    for (int p = 0; p < o.placements; ++p) study.seeds.push_back(o.first_seed + p);
  study.run = [&](int k, std::uint64_t seed) {
    return run_head_trial(o, o.heads[static_cast<std::size_t>(k / o.placements)], seed);
  };
  study.check_kept = [](const std::string& result) {
    const json j = json::parse(result);
    require(j.contains("head") && j.contains("status") && j.contains("ok"),
            "a head-fit record lacks head, status or ok");
  };
  return run_study(study, o.run);
}

HeadStudySummary summarize_head_study(const StudyRun& run) {
  HeadStudySummary s;
  struct Acc {
    std::vector<double> vis, mesh, alpha, a, b, yaw, nose, ms;
    std::vector<std::vector<double>> curves;
  };
  std::map<std::string, Acc> acc;
  for (const auto& t : run.trials) {
    if (!t.ok()) {
      ++s.errors;
      continue;
    }
    const json j = json::parse(t.result);
    const std::string head = j.at("head").get<std::string>();
    for (const std::string& key : {head, std::string("all")}) {
      HeadSummary& h = s.heads[key];
      Acc& a = acc[key];
      ++h.trials;
      a.ms.push_back(j.at("ms").at("total").get<double>());
      if (!j.at("ok").get<bool>()) {
        ++h.failures[j.at("status").get<std::string>()];
        continue;
      }
      ++h.ok;
      a.vis.push_back(j.at("rmsd_visible_mm").get<double>());
      if (j.at("rmsd_mesh_mm").is_number()) a.mesh.push_back(j.at("rmsd_mesh_mm").get<double>());
      a.alpha.push_back(j.at("alpha_deg").get<double>());
      a.a.push_back(j.at("a_mm").get<double>());
      a.b.push_back(j.at("b_mm").get<double>());
      a.yaw.push_back(std::abs(j.at("yaw_error_deg").get<double>()));
      if (j.at("nose_error_mm").is_number()) a.nose.push_back(j.at("nose_error_mm").get<double>());
      a.curves.push_back(j.at("rmsd_per_generation_mm").get<std::vector<double>>());
    }
  }
  for (auto& [key, h] : s.heads) {
    Acc& a = acc[key];
    h.rmsd_visible_mm = stat(a.vis);
    h.rmsd_mesh_mm = stat(a.mesh);
    h.alpha_deg = stat(a.alpha);
    h.a_mm = stat(a.a);
    h.b_mm = stat(a.b);
    h.yaw_error_deg = stat(a.yaw);
    h.nose_error_mm = stat(a.nose);
    if (!a.ms.empty()) h.median_ms = median_of(a.ms);
    std::size_t len = 0;
    for (const auto& c : a.curves) len = std::max(len, c.size());
    for (std::size_t g = 0; g < len; ++g) {
      std::vector<double> v;
      for (const auto& c : a.curves) v.push_back(c[std::min(g, c.size() - 1)]);  // stopped: last
      const auto st = stat(v);
      h.curve_mean_mm.push_back(st.mean);
      h.curve_sd_mm.push_back(std::isfinite(st.sd) ? st.sd : 0.0);
    }
  }
  return s;
}

std::string to_json(const HeadStudySummary& s, const StudyRun& run) {
  json sum = json::object();
  for (const auto& [key, h] : s.heads) {
    json f = json::object();
    for (const auto& [st, n] : h.failures) f[st] = n;
    sum[key] = {{"trials", h.trials},
                {"ok", h.ok},
                {"failures", f},
                {"rmsd_visible_mm", to_json(h.rmsd_visible_mm)},
                {"rmsd_mesh_mm", to_json(h.rmsd_mesh_mm)},
                {"alpha_deg", to_json(h.alpha_deg)},
                {"a_mm", to_json(h.a_mm)},
                {"b_mm", to_json(h.b_mm)},
                {"yaw_error_deg", to_json(h.yaw_error_deg)},
                {"nose_error_mm", to_json(h.nose_error_mm)},
                {"median_ms", h.median_ms},
                {"rmsd_per_generation_mm", {{"mean", h.curve_mean_mm}, {"sd", h.curve_sd_mm}}}};
  }
  json trials = json::array();
  for (const auto& t : run.trials) {
    if (t.ok())
      trials.push_back(json::parse(t.result));
    else
      trials.push_back({{"trial", t.index}, {"seed", t.seed}, {"error", t.error}});
  }
  return json{{"summary", sum}, {"errors", s.errors}, {"trials", trials}}.dump(1);
}

std::string to_markdown(const HeadStudySummary& s) {
  std::ostringstream o;
  auto ms = [&](const HeadSummary::Stat& st, bool sd_only = false) {
    char buf[64];
    if (st.n == 0) return std::string("–");
    if (sd_only) {
      if (!std::isfinite(st.sd)) return std::string("–");
      std::snprintf(buf, sizeof buf, "%.2f", st.sd);
    } else if (std::isfinite(st.sd)) {
      std::snprintf(buf, sizeof buf, "%.2f (SD %.2f)", st.mean, st.sd);
    } else {
      std::snprintf(buf, sizeof buf, "%.2f", st.mean);
    }
    return std::string(buf);
  };
  o << "| head | fits | RMSD visible (mm) | RMSD mesh (mm) | SD α (°) | SD a (mm) | SD b = c (mm) "
       "| yaw error (°) | nose error (mm) | median ms |\n"
       "|---|---|---|---|---|---|---|---|---|---|\n";
  o << "| thesis (styrofoam head, 10 placements) | 10/10 | 2.61 (SD 0.27) | 3.6 (SD 0.75) | 0.95 | "
       "0.64 | 2.3 | – | – | – |\n";
  for (const auto& [key, h] : s.heads) {
    char t[32];
    std::snprintf(t, sizeof t, "%.0f", h.median_ms);
    o << "| " << key << " | " << h.ok << "/" << h.trials << " | " << ms(h.rmsd_visible_mm) << " | "
      << ms(h.rmsd_mesh_mm) << " | " << ms(h.alpha_deg, true) << " | " << ms(h.a_mm, true) << " | "
      << ms(h.b_mm, true) << " | " << ms(h.yaw_error_deg) << " | " << ms(h.nose_error_mm) << " | "
      << t << " |\n";
  }
  for (const auto& [key, h] : s.heads)
    for (const auto& [st, n] : h.failures) o << "\n" << key << ": " << n << " × " << st;
  if (s.errors > 0) o << "\n" << s.errors << " trials threw (see results.json)";
  o << "\n";
  return o.str();
}

}  // namespace hemline::task
