// pybind11 bindings of the spread-garment detector (module detect, thesis 4.2): turning-function
// matching, CSS corners, the detector on a Frame, and the simulated test set.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "convert.hpp"
#include "hemline/core/error.hpp"
#include "hemline/detect/spread.hpp"
#include "hemline/sim/spread_scenes.hpp"

using namespace hemline;

namespace {

detect::Polygon2 polygon_from(py::array_t<double, py::array::c_style | py::array::forcecast> a,
                              const char* what) {
  require(a.ndim() == 2 && a.shape(1) == 2, what, ": expected an N x 2 array, got ndim ", a.ndim());
  detect::Polygon2 p;
  for (py::ssize_t i = 0; i < a.shape(0); ++i) p.emplace_back(a.at(i, 0), a.at(i, 1));
  return p;
}

}  // namespace

void bind_detect(py::module_& m) {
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
        for (const auto& s : sim::spread_test_set()) {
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
        for (const auto& s : sim::spread_test_set())
          if (s.id == id) return std::make_unique<sim::Workcell>(s.scene, seed);
        fail("spread_test_workcell: no scene '", id, "' (see spread_test_set())");
      },
      py::arg("id"), py::arg("seed") = 1, "A workcell with one scene of the spread test set");
  m.def(
      "spread_truth",
      [](const sim::Workcell& w) {
        py::list out;
        for (const auto& t : sim::spread_truth(w)) {
          py::dict d;
          d["name"] = t.name;
          d["a"] = t.a;
          d["b"] = t.b;
          out.append(d);
        }
        return out;
      },
      py::arg("workcell"), "Ground-truth openings (ends on the table) of the first garment");
}
