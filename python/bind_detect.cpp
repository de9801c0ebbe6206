// pybind11 bindings of the detectors (module detect, thesis 4.2, 4.3): turning-function matching,
// CSS corners, the spread detector on a Frame and its simulated test set, the held-up detector,
// the initial and boundary grasps, and the interactive trial of the task module.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "convert.hpp"
#include "hemline/core/error.hpp"
#include "hemline/detect/grasp.hpp"
#include "hemline/detect/held.hpp"
#include "hemline/detect/spread.hpp"
#include "hemline/task/held_trial.hpp"
#include "hemline/task/spread_study.hpp"
#include "hemline/topology/cycles.hpp"
#include "hemline/topology/skeleton_graph.hpp"
#include "hemline/vision/depth_edges.hpp"
#include "hemline/vision/thinning.hpp"

using namespace hemline;

std::vector<Eigen::Vector3d> points_from(
    py::array_t<double, py::array::c_style | py::array::forcecast> a, const char* what) {
  require(a.ndim() == 2 && a.shape(1) == 3, what, ": expected an N x 3 array, got ndim ", a.ndim());
  std::vector<Eigen::Vector3d> p;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) p.emplace_back(a.at(i, 0), a.at(i, 1), a.at(i, 2));
  return p;
}

py::object json_of(const std::string& s) {
  return py::module_::import("json").attr("loads")(s);
}

namespace {

// A list of N x 3 arrays (e.g. several frames' detected loops).
std::vector<std::vector<Eigen::Vector3d>> loops_from(
    const std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>>& loops,
    const char* what) {
  std::vector<std::vector<Eigen::Vector3d>> l;
  for (const auto& a : loops) l.push_back(points_from(a, what));
  return l;
}

detect::Polygon2 polygon_from(py::array_t<double, py::array::c_style | py::array::forcecast> a,
                              const char* what) {
  require(a.ndim() == 2 && a.shape(1) == 2, what, ": expected an N x 2 array, got ndim ", a.ndim());
  detect::Polygon2 p;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) p.emplace_back(a.at(i, 0), a.at(i, 1));
  return p;
}

template <class T, int Flags>
Image<T> image_from(const py::array_t<T, Flags>& a, const char* what) {
  require(a.ndim() == 2, what, ": expected an H x W array, got ndim ", a.ndim());
  Image<T> im(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::memcpy(im.data(), a.data(), im.size() * sizeof(T));
  return im;
}

template <class T>
py::array_t<T> array_of(const Image<T>& im) {
  py::array_t<T> a({static_cast<py::ssize_t>(im.height()), static_cast<py::ssize_t>(im.width())});
  std::memcpy(a.mutable_data(), im.data(), im.size() * sizeof(T));
  return a;
}

}  // namespace

void bind_detect(py::module_& m) {
  m.def(
      "zhang_suen_thinning",
      [](const py::object& img_in) {
        const auto img = int_array<std::uint8_t>(img_in, "image");
        return array_of(vision::zhang_suen_thinning(image_from(img, "zhang_suen_thinning")));
      },
      py::arg("image"), "Zhang & Suen thinning of an H x W uint8 image (non-zero = set) -> 0/1");
  m.def(
      "depth_normal_edges",
      [](py::array_t<float, py::array::c_style | py::array::forcecast> depth, const Camera& cam,
         int median, int normal_range, int angle_range, double threshold, double jump_factor) {
        vision::DepthEdgeOptions o;
        o.median = median;
        o.normal_range = normal_range;
        o.angle_range = angle_range;
        o.threshold = threshold;
        o.jump_factor = jump_factor;
        return array_of(
            vision::depth_normal_edges(image_from(depth, "depth_normal_edges"), cam, o));
      },
      py::arg("depth"), py::arg("camera"), py::arg("median") = 3, py::arg("normal_range") = 2,
      py::arg("angle_range") = 3, py::arg("threshold") = 0.89, py::arg("jump_factor") = 0.0,
      "Surface-normal edges (0/1, H x W) of a metric depth image (NaN = no depth); jump_factor "
      "> 0: depth jumps over jump_factor * z split surfaces (one-pixel occluding boundaries)");
  m.def(
      "simple_cycles",
      [](int n, const std::vector<std::pair<int, int>>& edges, std::size_t max_cycles) {
        std::vector<topology::MultigraphEdge> e;
        for (const auto& [a, b] : edges) e.push_back({a, b});
        topology::CycleLimits l;
        l.max_cycles = max_cycles;
        const topology::CycleSearch s = topology::simple_cycles(n, e, l);
        py::dict d;
        d["cycles"] = s.cycles;
        d["complete"] = s.complete;
        return d;
      },
      py::arg("vertex_count"), py::arg("edges"), py::arg("max_cycles") = 100000,
      "All simple cycles of a multigraph (edge-id lists; loops and parallel edges allowed)");
  m.def(
      "skeleton_graph",
      [](const py::object& thinned_in) {
        const auto thinned = int_array<std::uint8_t>(thinned_in, "thinned image");
        const topology::SkeletonGraph g =
            topology::skeleton_graph(image_from(thinned, "skeleton_graph"));
        py::dict d;
        std::vector<std::pair<int, int>> edges;
        std::vector<std::vector<std::array<int, 2>>> paths;
        for (const auto& e : g.edges) {
          edges.emplace_back(e.a, e.b);
          std::vector<std::array<int, 2>> p;
          for (const auto& q : e.path) p.push_back({q.x(), q.y()});
          paths.push_back(std::move(p));
        }
        d["vertex_count"] = g.vertices.size();
        d["edges"] = edges;
        d["paths"] = paths;
        return d;
      },
      py::arg("thinned"),
      "Skeleton multigraph of a thinned image: vertex_count, edges (a, b), paths of (u, v)");
  m.def(
      "turning_distance",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a,
         py::array_t<double, py::array::c_style | py::array::forcecast> b) {
        const detect::TurningMatch r =
            detect::match_turning(detect::turning_function(polygon_from(a, "turning_distance a")),
                                  detect::turning_function(polygon_from(b, "turning_distance b")));
        py::dict d;
        d["distance"] = r.distance;
        d["shift"] = r.shift;
        d["rotation"] = r.rotation;
        return d;
      },
      py::arg("a"), py::arg("b"),
      "Turning-function distance m(a, b) of eq. 4.8 (exact), with the shift u and rotation phi");
  m.def(
      "css_corners",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> curve, double spacing,
         double sigma, double max_angle_deg) {
        vision::CssOptions o;
        o.sigma = sigma;
        o.max_angle_deg = max_angle_deg;
        const auto c = vision::resample_closed(polygon_from(curve, "css_corners"), spacing);
        const auto idx = vision::css_corners(c, o);
        py::array_t<double> out({static_cast<py::ssize_t>(idx.size()), py::ssize_t{2}});
        for (std::size_t i = 0; i < idx.size(); ++i)
          for (int k = 0; k < 2; ++k) out.mutable_at(i, k) = c[idx[i]][k];
        return out;
      },
      py::arg("curve"), py::arg("spacing"), py::arg("sigma") = 3.0,
      py::arg("max_angle_deg") = 162.0,
      "Corners (K x 2) of a closed curve resampled at `spacing` (He & Yung CSS detector)");
  m.def(
      "detect_spread",
      [](const Frame& f, std::optional<std::array<double, 4>> table, const std::string& templates,
         bool grabcut, double scale) {
        detect::SpreadDetectorOptions o;
        o.templates = detect::templates_by_name(templates);
        if (table) {
          const Eigen::Vector3d n((*table)[0], (*table)[1], (*table)[2]);
          require(n.allFinite() && n.norm() > 0, "detect_spread: table normal must be non-zero");
          o.table = vision::Plane{n.normalized(), (*table)[3] / n.norm()};
        }
        o.segmentation.grabcut = grabcut;
        o.segmentation.scale = scale;
        const detect::SpreadDetection d = detect::detect_spread(f, o);
        return py::module_::import("json").attr("loads")(detect::to_json(d));
      },
      py::arg("frame"), py::arg("table") = py::none(), py::arg("templates") = "thesis",
      py::arg("grabcut") = true, py::arg("scale") = 0.5,
      "Opening detection on a spread garment (thesis 4.2). table: (nx, ny, nz, d) or None for a "
      "RANSAC fit; templates: 'thesis', 'all', a directory or a comma list of names/files. Returns "
      "the detection as a dict "
      "(status, category, scores, openings with a/b/rectangle/abcm_points, skeleton, polygon).");
  m.def(
      "spread_test_set",
      [] {
        py::list out;
        for (const auto& s : task::spread_test_set()) {
          py::dict d;
          d["id"] = s.id;
          d["category"] = s.category;
          d["table"] = s.table;
          out.append(d);
        }
        return out;
      },
      "The 72 simulated spread-garment scenes (ids, categories, tables)");
  m.def(
      "spread_test_workcell",
      [](const std::string& id, std::uint64_t seed) {
        for (const auto& s : task::spread_test_set())
          if (s.id == id) return std::make_unique<sim::Workcell>(s.scene, seed);
        fail("spread_test_workcell: no scene '", id, "' (see spread_test_set())");
      },
      py::arg("id"), py::arg("seed") = 1, "A workcell with one scene of the spread test set");
  m.def(
      "spread_truth",
      [](const sim::Workcell& w) {
        py::list out;
        for (const auto& t : task::spread_truth(w)) {
          py::dict d;
          d["name"] = t.name;
          d["a"] = t.a;
          d["b"] = t.b;
          out.append(d);
        }
        return out;
      },
      py::arg("workcell"), "Ground-truth openings (ends on the table) of the first garment");
  m.def(
      "detect_held",
      [](py::array_t<float, py::array::c_style | py::array::forcecast> depth, const Camera& cam,
         double expected_length, std::optional<std::array<int, 4>> roi, double max_depth,
         int normal_range, double threshold,
         std::optional<py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>>
             exclude,
         double jump_factor, double length_tolerance, double length_weight, double min_facing,
         int depth_radius, const std::vector<std::vector<double>>& extra_edges) {
        detect::HeldOptions o;
        o.depth_radius = depth_radius;
        o.expected_length_m = expected_length;
        o.length_tolerance = length_tolerance;
        o.length_weight = length_weight;
        o.min_facing = min_facing;
        if (roi) o.roi = PixelBox{(*roi)[0], (*roi)[1], (*roi)[2], (*roi)[3]};
        o.max_depth_m = max_depth;
        o.edges.normal_range = normal_range;
        o.edges.threshold = threshold;
        o.edges.jump_factor = jump_factor;
        for (std::size_t i = 0; i < extra_edges.size(); ++i) {
          const auto& e = extra_edges[i];
          require(e.size() == 2 || e.size() == 3, "detect_held: extra_edges[", i, "] has ",
                  e.size(), " values, not (normal_range, threshold[, jump_factor])");
          require(std::isfinite(e[0]) && e[0] == std::round(e[0]), "detect_held: extra_edges[", i,
                  "]: normal range ", e[0], " is not an integer");
          vision::DepthEdgeOptions x = o.edges;
          x.normal_range = static_cast<int>(e[0]);
          x.threshold = e[1];
          x.jump_factor = e.size() == 3 ? e[2] : 0.0;
          o.extra_edges.push_back(x);
        }
        std::optional<BinaryImage> ex;
        if (exclude) ex = image_from(*exclude, "detect_held: exclude");
        const detect::HeldDetection d =
            detect::detect_held(image_from(depth, "detect_held"), cam, o, ex ? &*ex : nullptr);
        return json_of(detect::to_json(d));
      },
      py::arg("depth"), py::arg("camera"), py::arg("expected_length") = 0.0,
      py::arg("roi") = py::none(), py::arg("max_depth") = 0.0, py::arg("normal_range") = 2,
      py::arg("threshold") = 0.89, py::arg("exclude") = py::none(), py::arg("jump_factor") = 0.0,
      py::arg("length_tolerance") = 0.5, py::arg("length_weight") = 0.0,
      py::arg("min_facing") = 0.0, py::arg("depth_radius") = -1,
      py::arg("extra_edges") = std::vector<std::vector<double>>{},
      "The opening of a held-up garment (thesis 4.3.2) in a metric depth image: roi = (u0, v0, "
      "u1, v1), max_depth (m, 0 = none), exclude = H x W mask of pixels to ignore; cycles within "
      "length_tolerance of expected_length are candidates, ranked by convexity ratio - "
      "length_weight * |length / expected - 1| (0 = the best ratio, the thesis); cycles whose 3-D "
      "points face the camera less than min_facing (|cos| of their plane's normal to the view "
      "ray; 0 = no test) are not selected; the 3-D output takes each cycle pixel's nearest depth "
      "within depth_radius px (-1 = the convexity test's 2); extra_edges = [(normal_range, "
      "threshold[, jump_factor]), ...]: more edge settings whose cycles are candidates too. "
      "Returns the "
      "detection as a dict (status, counts, candidates and the selected one, cycle, boundary, "
      "abcm_points, timings).");
  m.def(
      "initial_grasp",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> points,
         const std::string& opening_end, double line_offset) {
        detect::InitialGraspOptions o;
        o.opening_end = detect::parse_opening_end(opening_end);
        o.line_offset = line_offset;
        return json_of(
            detect::to_json(detect::initial_grasp(points_from(points, "initial_grasp"), o)));
      },
      py::arg("points"), py::arg("opening_end") = "wider", py::arg("line_offset") = 0.5,
      "The initial grasp (thesis eq. 4.15) of a garment lying on the table from its N x 3 world "
      "points (z up): PCA, v1 sign by the width profile, grasp line, Q, hand, pre-grasp and grasp "
      "poses. Returns a dict.");
  py::class_<detect::BoundaryGraspPlanner>(
      m, "BoundaryGraspPlanner",
      "The boundary grasp (thesis eqs. 4.16-4.19) over consecutive frames: update() with each "
      "frame's N x 3 boundary returns the grasp for that frame as a dict.")
      .def(py::init([](const std::string& hand, const Eigen::Vector3d& robot_point,
                       const Eigen::Vector3d& camera_point, double segment_length) {
             detect::BoundaryGraspOptions o;
             o.segment_length_m = segment_length;
             return detect::BoundaryGraspPlanner(robot::parse_hand(hand), robot_point, camera_point,
                                                 o);
           }),
           py::arg("hand"), py::arg("robot_point"), py::arg("camera_point"),
           py::arg("segment_length") = 0.05)
      .def(
          "update",
          [](detect::BoundaryGraspPlanner& p,
             py::array_t<double, py::array::c_style | py::array::forcecast> b) {
            return json_of(
                detect::to_json(p.update(points_from(b, "BoundaryGraspPlanner.update"))));
          },
          py::arg("boundary"))
      .def("reset", &detect::BoundaryGraspPlanner::reset);
  m.def(
      "loop_disagreement",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a,
         py::array_t<double, py::array::c_style | py::array::forcecast> b) {
        return detect::loop_disagreement_m(points_from(a, "loop_disagreement"),
                                           points_from(b, "loop_disagreement"));
      },
      py::arg("a"), py::arg("b"),
      "How far apart two detected loops (N x 3) are (m): the larger of the two mean distances, "
      "each loop's points to the other's closed polyline.");
  m.def(
      "loop_shape",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> loop,
         std::array<double, 3> eye) {
        const detect::LoopShape s = detect::loop_shape(points_from(loop, "loop_shape"),
                                                       Eigen::Vector3d(eye[0], eye[1], eye[2]));
        py::dict d;
        d["openness"] = s.openness;
        d["facing"] = s.facing;
        return d;
      },
      py::arg("loop"), py::arg("eye"),
      "How open a loop of points (N x 3) is and how squarely it faces eye: {'openness' "
      "(sqrt(l2 / l1) of its PCA: 1 round, ~0 a slit), 'facing' (|cos| of its plane's normal to "
      "the ray from its centre to eye: 1 facing, 0 edge-on)}.");
  m.def(
      "cycle_depths",
      [](py::array_t<float, py::array::c_style | py::array::forcecast> depth,
         const std::vector<std::array<int, 2>>& chain, int r0, int r1) {
        std::vector<Eigen::Vector2i> px;
        for (const auto& p : chain) px.emplace_back(p[0], p[1]);
        const std::vector<float> z =
            detect::cycle_depths(image_from(depth, "cycle_depths"), px, r0, r1);
        py::array_t<float> out(static_cast<py::ssize_t>(z.size()));
        std::copy(z.begin(), z.end(), out.mutable_data());
        return out;
      },
      py::arg("depth"), py::arg("chain"), py::arg("r0") = 2, py::arg("r1") = 2,
      "The depth of each pixel (u, v) of a closed chain: the nearest depth within r0 px; with r1 "
      "> r0 the nearest within one of r0 ... r1 px, chosen along the chain for the least depth "
      "change (+ 1 mm per pixel and radius step). NaN: none within r1.");
  m.def(
      "frame_consensus",
      [](const std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>>& loops,
         double tolerance_m) {
        const detect::FrameConsensus c =
            detect::frame_consensus(loops_from(loops, "frame_consensus"), tolerance_m);
        py::dict d;
        d["index"] = c.index;
        d["support"] = c.support;
        return d;
      },
      py::arg("loops"), py::arg("tolerance_m") = 0.02,
      "Of several frames' detected loops, the one most others agree with (loop_disagreement <= "
      "tolerance_m; ties: the latest): {'index', 'support' (itself included)}.");
  m.def(
      "look_answer",
      [](const std::vector<py::array_t<double, py::array::c_style | py::array::forcecast>>& loops,
         double tolerance_m, int consensus_frames) {
        const detect::LookAnswer a =
            detect::look_answer(loops_from(loops, "look_answer"), tolerance_m, consensus_frames);
        py::dict d;
        d["index"] = a.index;
        d["agreeing"] = a.agreeing;
        return d;
      },
      py::arg("loops"), py::arg("tolerance_m") = 0.02, py::arg("consensus_frames") = 3,
      "A look's answer from its frames' loops: frame_consensus's frame if consensus_frames agree "
      "with it, else the latest: {'index', 'agreeing' (the frames within the tolerance of it)}.");
  m.def(
      "held_trial",
      [](const std::string& garment, std::uint64_t seed, const py::object& settings) {
        task::HeldTrialSettings s = task::held_trial_settings(sim::garment_kind(garment));
        if (!settings.is_none())
          task::apply_json(s,
                           py::module_::import("json").attr("dumps")(settings).cast<std::string>(),
                           "held_trial(settings=...)");
        std::string result;
        {
          py::gil_scoped_release release;
          result = task::to_json(task::run_held_trial(s, seed));
        }
        return json_of(result);
      },
      py::arg("garment") = "knit_cap", py::arg("seed") = 1, py::arg("settings") = py::none(),
      "One interactive detection and grasping trial in the simulated workcell (thesis 4.3.4): "
      "initial grasp, held detection, boundary grasp, scored against the ground truth. "
      "`settings`: a dict of settings by the names of held_trial_settings(garment) (nested dicts "
      "for nested settings) that replace the garment's; unknown names raise ValueError. Returns "
      "a dict per stage.");
  m.def(
      "held_trial_settings",
      [](const std::string& garment) {
        return json_of(task::to_json(task::held_trial_settings(sim::garment_kind(garment))));
      },
      py::arg("garment") = "knit_cap",
      "The settings held_trial() runs a garment kind with, every one by name (the record "
      "`hemline task held` writes to OUT/<garment>/settings.json).");
}
