// pybind11 bindings of the head module's fit (thesis 6.2.1) and its study in the workcell.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <numbers>

#include "convert.hpp"
#include "hemline/head/ellipsoid.hpp"
#include "hemline/head/fit.hpp"
#include "hemline/task/cap_learning.hpp"
#include "hemline/task/head_study.hpp"

using namespace hemline;

namespace {

constexpr double kDeg = 180 / std::numbers::pi;

head::HeadFitOptions fit_options(const py::object& options, const char* who) {
  head::HeadFitOptions o;
  if (!options.is_none())
    task::apply_json(o, py::module_::import("json").attr("dumps")(options).cast<std::string>(),
                     who);
  return o;
}

py::dict ellipsoid_dict(const head::Ellipsoid& e) {
  py::dict d;
  d["center"] = e.center;
  d["axes"] = e.axes;
  d["a"] = e.a;
  d["b"] = e.b;
  d["c"] = e.c;
  return d;
}

py::dict fit_dict(const head::HeadFit& f) {
  py::dict d;
  d["status"] = std::string(head::to_string(f.status));
  d["reason"] = f.reason;
  d["ok"] = f.ok();
  d["points"] = f.points;
  d["upper_points"] = f.upper_points;
  d["nose"] = f.nose;
  d["yaw_deg"] = f.yaw * kDeg;
  d["alpha_deg"] = f.alpha * kDeg;
  d["symmetry_m"] = f.symmetry_m;
  d["ncc"] = f.ncc;
  d["ellipsoid"] = f.ok() ? py::object(ellipsoid_dict(f.ellipsoid)) : py::none();
  d["initial"] =
      f.initial.a > 0 && f.nose.allFinite() ? py::object(ellipsoid_dict(f.initial)) : py::none();
  d["rmsd_m"] = f.rmsd_m;
  d["rmsd_per_generation_m"] = f.rmsd_per_generation;
  d["inlier_fraction"] = f.inlier_fraction;
  d["confidence"] = f.confidence;
  d["stop"] = std::string(policy::to_string(f.stop));
  py::dict ms;
  ms["symmetry"] = f.symmetry_ms;
  ms["nose"] = f.nose_ms;
  ms["alpha"] = f.alpha_ms;
  ms["cmaes"] = f.cmaes_ms;
  d["ms"] = ms;
  return d;
}

}  // namespace

void bind_head(py::module_& m) {
  m.def(
      "point_ellipsoid_distance",
      [](const head::Ellipsoid& e,
         py::array_t<double, py::array::c_style | py::array::forcecast> points) {
        const auto pts = points_from(points, "point_ellipsoid_distance(points)");
        Eigen::VectorXd dist(static_cast<Eigen::Index>(pts.size()));
        Eigen::MatrixXd closest(static_cast<Eigen::Index>(pts.size()), 3);
        for (std::size_t i = 0; i < pts.size(); ++i) {
          const head::ClosestPoint c = head::closest_point(e, pts[i]);
          dist[static_cast<Eigen::Index>(i)] = c.distance;
          closest.row(static_cast<Eigen::Index>(i)) = c.point.transpose();
        }
        return py::make_tuple(dist, closest);
      },
      py::arg("ellipsoid"), py::arg("points"),
      "Exact distances of N x 3 points from the ellipsoid's surface (Eberly's method) and the "
      "closest surface points: (distances N, closest N x 3).");
  m.def(
      "head_fit_options", [] { return json_of(task::to_json(head::HeadFitOptions{})); },
      "The head fit's options by name, with their defaults (the keys fit_head(options=...) "
      "takes).");
  m.def(
      "fit_head",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> points,
         const Eigen::Vector3d& viewpoint, const py::object& options) {
        const auto pts = points_from(points, "fit_head(points)");
        const head::HeadFitOptions o = fit_options(options, "fit_head(options=...)");
        head::HeadFit f;
        {
          py::gil_scoped_release release;
          f = head::fit_head(pts, viewpoint, o);
        }
        return fit_dict(f);
      },
      py::arg("points"), py::arg("viewpoint"), py::arg("options") = py::none(),
      "The head's ellipsoid (thesis 6.2.1) from its points (N x 3, world frame, z up) seen from "
      "`viewpoint` (the camera's position). `options`: a dict of head_fit_options() names. "
      "Returns a dict: status ('ok' or why not, with 'reason'), the ellipsoid (center, axes "
      "u v w as columns, a, b, c), nose, yaw_deg, alpha_deg, rmsd_m, the RMSD per generation, "
      "confidence and the split of the time (ms).");
  m.def(
      "head_trial",
      [](const std::string& head, std::uint64_t seed, const py::object& options,
         const std::filesystem::path& shared_data) {
        task::HeadStudyOptions o;
        o.shared_data = shared_data;
        o.fit = fit_options(options, "head_trial(options=...)");
        std::string r;
        {
          py::gil_scoped_release release;
          r = task::run_head_trial(o, head, seed);
        }
        return json_of(r);
      },
      py::arg("head") = "lee_perry_smith", py::arg("seed") = 10001, py::arg("options") = py::none(),
      py::arg("shared_data") = std::filesystem::path(),
      "One trial of `hemline head study`: the head scan placed on the table by `seed`, seen by "
      "the virtual Kinect from 45 deg above, fitted and scored against the mesh; its record. "
      "shared_data: the folder holding the head scans (empty: $HEMLINE_SHARED_DATA, else "
      "../shared/data).");
  m.def(
      "cap_episode",
      [](const std::vector<double>& control, const std::string& head, std::uint64_t seed,
         const std::filesystem::path& shared_data, double x, double y, double yaw_deg) {
        task::CapHeadOptions h;
        h.head = head;
        h.shared_data = shared_data;
        h.x_m = x;
        h.y_m = y;
        h.yaw_deg = yaw_deg;
        std::string r;
        {
          py::gil_scoped_release release;
          const task::CapScene scene = task::make_cap_scene(h, seed);
          r = task::to_json(task::run_cap_policy_episode(scene, {}, control, seed));
        }
        return json_of(r);
      },
      py::arg("control"), py::arg("head") = "lee_perry_smith", py::arg("seed") = 1,
      py::arg("shared_data") = std::filesystem::path(), py::arg("x") = 0.0, py::arg("y") = 0.0,
      py::arg("yaw_deg") = 0.0,
      "One knit-cap episode of `hemline policy cap-episode` (thesis 6.3.3): the head fitted on "
      "the virtual Kinect's view (head='ellipsoid': the built-in head, its truth), the policy's "
      "control points (rad, each in [0, pi/2]; others raise ValueError) executed around it; the "
      "episode as a dict (result perfect/successful/failed/no_head, failure, theta_fail, value, "
      "...).");
  m.def(
      "cap_learning_session",
      [](const std::string& head, std::uint64_t seed, int episode_limit, int evaluation_runs,
         const std::filesystem::path& shared_data) {
        task::CapLearningOptions o;
        o.head.head = head;
        o.head.shared_data = shared_data;
        o.episode_limit = episode_limit;
        o.evaluation_runs = evaluation_runs;
        std::string r;
        {
          py::gil_scoped_release release;
          r = task::to_json(task::run_cap_learning_session(o, seed));
        }
        return json_of(r);
      },
      py::arg("head") = "lee_perry_smith", py::arg("seed") = 10001, py::arg("episode_limit") = 150,
      py::arg("evaluation_runs") = 10, py::arg("shared_data") = std::filesystem::path(),
      "One learning session of `hemline policy learn-cap`: surrogate-assisted Active-CMA-ES "
      "(lambda = 9) until more than half of a generation is firm or the budget is spent, then "
      "the evaluation runs; the session as a dict (learned, episodes, policy, generations, "
      "evaluation, counts).");
  m.def(
      "head_study",
      [](const std::filesystem::path& out, int placements, const std::vector<std::string>& heads,
         std::uint64_t first_seed, int threads, const py::object& options,
         const std::filesystem::path& shared_data, bool resume, const std::string& shard,
         int views) {
        task::HeadStudyOptions o;
        o.shared_data = shared_data;
        o.run.resume = resume;
        if (!shard.empty()) o.run.shard = task::Shard::parse(shard);
        o.views = views;
        o.placements = placements;
        if (!heads.empty()) o.heads = heads;
        o.first_seed = first_seed;
        o.fit = fit_options(options, "head_study(options=...)");
        o.run.dir = out;
        o.run.threads = threads;
        std::string r;
        {
          py::gil_scoped_release release;
          const task::StudyRun run = task::run_head_study(o);
          r = task::to_json(task::summarize_head_study(run), run);
        }
        return json_of(r);
      },
      py::arg("out"), py::arg("placements") = 10, py::arg("heads") = std::vector<std::string>{},
      py::arg("first_seed") = 10001, py::arg("threads") = 2, py::arg("options") = py::none(),
      py::arg("shared_data") = std::filesystem::path(), py::arg("resume") = false,
      py::arg("shard") = "", py::arg("views") = 1,
      "`hemline head study` as a function: runs the study into `out` (settings.json, "
      "trials.jsonl; resume=True keeps the trials of an earlier run with the same settings, "
      "shard='K/N' runs only that shard) and returns results.json's object {summary, errors, "
      "trials}. heads: empty = all three; views=2 adds a second Kinect.");
}
