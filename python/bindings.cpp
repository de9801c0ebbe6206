// pybind11 bindings of hemline's core and io. Cloud channels are numpy views (no copy); images
// are copied into / out of numpy arrays. hemline::InvalidArgument becomes ValueError.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <cstring>
#include <map>
#include <memory>

#include "convert.hpp"
#include "hemline/core/camera.hpp"
#include "hemline/core/frame.hpp"
#include "hemline/filter/filter.hpp"
#include "hemline/filter/primitive_file.hpp"
#include "hemline/filter/tabletop.hpp"
#include "hemline/io/camera_json.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/obj.hpp"
#include "hemline/io/pcd.hpp"
#include "hemline/io/ply.hpp"
#include "hemline/io/rgbd.hpp"
#include "hemline/io/sequence.hpp"
#include "hemline/model/experiments.hpp"
#include "hemline/robot/model.hpp"
#include "hemline/sim/synthetic.hpp"
#include "hemline/topology/curves.hpp"

namespace py = pybind11;
using namespace hemline;

void bind_policy(py::module_& m);  // bind_policy.cpp
void bind_sim(py::module_& m);     // bind_sim.cpp
void bind_detect(py::module_& m);  // bind_detect.cpp
void bind_head(py::module_& m);    // bind_head.cpp

namespace {

// Shape of a per-point channel with `comps` components: (H, W[, comps]) or (N[, comps]).
std::vector<py::ssize_t> channel_shape(const OrganizedCloud& c, int comps) {
  std::vector<py::ssize_t> s;
  if (c.is_organized())
    s = {c.height(), c.width()};
  else
    s = {static_cast<py::ssize_t>(c.size())};
  if (comps > 1) s.push_back(comps);
  return s;
}

// Views of a cloud's channels (no copy) that never dangle. Each view's base is a ViewPin that
// keeps the cloud's Python object alive and is registered under the cloud's address and
// channel. Before a binding lets C++ reallocate or replace a channel (apply_filter, enable_*,
// assigning Frame.cloud), detach_views() moves the channel's buffer into the pins of its live
// views (they keep showing it: a snapshot, valid memory) and gives the cloud a copy, so a view
// never aliases memory the cloud has freed or handed on (apply_filter's spare buffers).
enum class Channel { Xyz, Rgb, Normal, Label, Intensity };

struct ViewPin {
  const OrganizedCloud* cloud = nullptr;
  Channel channel = Channel::Xyz;
  py::object owner;              ///< the cloud's Python object while the view shows its buffer
  std::shared_ptr<void> stolen;  ///< the buffer after detach_views
  ~ViewPin();
};

std::multimap<const OrganizedCloud*, ViewPin*>& pins() {
  static std::multimap<const OrganizedCloud*, ViewPin*> p;  // guarded by the GIL
  return p;
}

ViewPin::~ViewPin() {
  if (!cloud) return;
  auto [a, b] = pins().equal_range(cloud);
  for (auto it = a; it != b; ++it)
    if (it->second == this) {
      pins().erase(it);
      break;
    }
}

template <class T>
void steal(std::vector<T>& channel, const std::vector<ViewPin*>& holders) {
  auto kept = std::make_shared<std::vector<T>>(std::move(channel));
  channel = *kept;  // the cloud goes on with a copy
  for (ViewPin* p : holders) {
    p->stolen = kept;
    p->owner = py::none();
    p->cloud = nullptr;
  }
}

/// Call before C++ may reallocate or replace `c`'s channels.
void detach_views(OrganizedCloud& c) {
  auto [a, b] = pins().equal_range(&c);
  std::map<Channel, std::vector<ViewPin*>> by;
  for (auto it = a; it != b; ++it) by[it->second->channel].push_back(it->second);
  pins().erase(a, b);
  for (const auto& [ch, holders] : by) {
    switch (ch) {
      case Channel::Xyz:
        steal(c.xyz(), holders);
        break;
      case Channel::Rgb:
        steal(c.rgb(), holders);
        break;
      case Channel::Normal:
        steal(c.normal(), holders);
        break;
      case Channel::Label:
        steal(c.label(), holders);
        break;
      case Channel::Intensity:
        steal(c.intensity(), holders);
        break;
    }
  }
}

template <class T>
py::array view(py::object owner, const OrganizedCloud& c, Channel ch, T* data, int comps) {
  const auto shape = channel_shape(c, comps);
  std::vector<py::ssize_t> strides(shape.size());
  py::ssize_t s = sizeof(T);
  for (int i = static_cast<int>(shape.size()) - 1; i >= 0; --i) {
    strides[static_cast<std::size_t>(i)] = s;
    s *= shape[static_cast<std::size_t>(i)];
  }
  auto* pin = new ViewPin{&c, ch, owner, nullptr};
  pins().emplace(&c, pin);
  py::capsule base(pin, [](void* p) { delete static_cast<ViewPin*>(p); });
  return py::array(py::dtype::of<T>(), shape, strides, data, base);
}

template <class T, int Flags>
void assign(OrganizedCloud& c, T* dst, const py::array_t<T, Flags>& a, int comps,
            const char* name) {
  const std::size_t want = c.size() * static_cast<std::size_t>(comps);
  require(static_cast<std::size_t>(a.size()) == want, "OrganizedCloud.", name, ": array has ",
          a.size(), " values, the cloud needs ", want, " (", c.height(), " x ", c.width(),
          comps > 1 ? to_message(" x ", comps) : std::string(), ")");
  std::memcpy(dst, a.data(), want * sizeof(T));
}

py::array_t<float> depth_to_numpy(const DepthImage& d) {
  py::array_t<float> a({d.height(), d.width()});
  std::memcpy(a.mutable_data(), d.data(), d.size() * sizeof(float));
  return a;
}
DepthImage depth_from_numpy(py::array_t<float, py::array::c_style | py::array::forcecast> a) {
  require(a.ndim() == 2, "depth image must be a 2-D array (H x W), got ", a.ndim(), " dimensions");
  DepthImage d(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::memcpy(d.data(), a.data(), d.size() * sizeof(float));
  return d;
}
py::array_t<std::uint8_t> color_to_numpy(const ColorImage& c) {
  py::array_t<std::uint8_t> a({c.height(), c.width(), 3});
  std::memcpy(a.mutable_data(), c.data(), c.size() * 3);
  return a;
}
ColorImage color_from_numpy(const py::object& a_in) {
  const auto a = int_array<std::uint8_t>(a_in, "colour image");
  require(a.ndim() == 3 && a.shape(2) == 3, "colour image must be an H x W x 3 uint8 array");
  ColorImage c(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
  std::memcpy(c.data(), a.data(), c.size() * 3);
  return c;
}

Pose pose_from_matrix(const Eigen::Matrix4d& M, const std::string& parent,
                      const std::string& child) {
  const double bottom = (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
  require(bottom < 1e-12, "pose matrix: last row must be [0 0 0 1]");
  return Pose::from_rotation_translation(parent, child, M.topLeftCorner<3, 3>(),
                                         M.topRightCorner<3, 1>());
}

}  // namespace

py::dict mesh_dict(const TriangleMesh& m) {
  py::dict d;
  py::array_t<double> v({static_cast<py::ssize_t>(m.vertices.size()), py::ssize_t{3}});
  std::memcpy(v.mutable_data(), m.vertices.data()->data(), m.vertices.size() * 3 * sizeof(double));
  py::array_t<int> t({static_cast<py::ssize_t>(m.triangles.size()), py::ssize_t{3}});
  std::memcpy(t.mutable_data(), m.triangles.data()->data(), m.triangles.size() * 3 * sizeof(int));
  d["vertices"] = v;
  d["triangles"] = t;
  return d;
}

TriangleMesh mesh_from(py::array_t<double, py::array::c_style | py::array::forcecast> v,
                       const py::object& triangles) {
  const auto t = int_array<int>(triangles, "triangles");
  require(v.ndim() == 2 && v.shape(1) == 3, "vertices must be an N x 3 array");
  require(t.ndim() == 2 && t.shape(1) == 3, "triangles must be an M x 3 integer array");
  TriangleMesh m;
  m.vertices.resize(static_cast<std::size_t>(v.shape(0)));
  m.triangles.resize(static_cast<std::size_t>(t.shape(0)));
  for (std::size_t i = 0; i < m.vertices.size(); ++i)
    m.vertices[i] = Eigen::Vector3d(v.at(i, 0), v.at(i, 1), v.at(i, 2));
  for (std::size_t i = 0; i < m.triangles.size(); ++i)
    m.triangles[i] = Eigen::Vector3i(t.at(i, 0), t.at(i, 1), t.at(i, 2));
  m.validate("mesh");
  return m;
}

namespace {

Eigen::Isometry3d iso(const Eigen::Matrix4d& M) {
  return pose_from_matrix(M, "world", "primitive").isometry();
}

py::dict result_dict(const filter::FilterResult& r) {
  py::dict d;
  py::list actions;
  for (const auto& a : r.actions) {
    py::dict x;
    x["action"] = a.action;
    x["line"] = a.line;
    x["points"] = a.points;
    actions.append(x);
  }
  py::dict groups;
  for (std::size_t g = 0; g < r.group_ids.size(); ++g)
    groups[py::str(r.group_ids[g])] = r.points_per_group[g];
  d["actions"] = actions;
  d["groups"] = groups;
  d["unmatched_primitives"] = r.unmatched_primitives;
  d["input_points"] = r.input_points;
  d["output_points"] = r.output_points;
  d["organized_output"] = r.organized_output;
  return d;
}

void bind_filter(py::module_& m) {
  py::enum_<robot::PrimitiveType>(m, "PrimitiveType")
      .value("BOX", robot::PrimitiveType::kBox)
      .value("ELLIPSOID", robot::PrimitiveType::kEllipsoid)
      .value("CYLINDER", robot::PrimitiveType::kCylinder)
      .value("CAPSULE", robot::PrimitiveType::kCapsule)
      .value("HALFSPACE", robot::PrimitiveType::kHalfSpace);
  py::class_<robot::Primitive>(
      m, "Primitive",
      "Filter primitive: type, 4x4 pose in the world, full extents (m), description")
      .def(py::init([](const std::string& type, const std::string& desc, const Eigen::Matrix4d& X,
                       const Eigen::Vector3d& ext) {
             robot::Primitive p{robot::parse_primitive_type(type), iso(X), ext, desc};
             p.validate("Primitive");
             return p;
           }),
           py::arg("type"), py::arg("description"), py::arg("pose") = Eigen::Matrix4d::Identity(),
           py::arg("extents") = Eigen::Vector3d::Ones())
      .def_readonly("type", &robot::Primitive::type)
      .def_readonly("description", &robot::Primitive::description)
      .def_readonly("extents", &robot::Primitive::extents)
      .def_property_readonly("pose",
                             [](const robot::Primitive& p) { return p.X_world_primitive.matrix(); })
      .def("contains", &robot::Primitive::contains, py::arg("p_world"), py::arg("padding") = 0.0)
      .def("__repr__", [](const robot::Primitive& p) {
        return to_message("<Primitive ", robot::to_string(p.type), " '", p.description, "'>");
      });
  m.def("read_primitives", &filter::read_primitives, py::arg("path"));
  m.def("write_primitives_json", &filter::write_primitives_json, py::arg("path"),
        py::arg("primitives"));
  py::class_<filter::FilterConfig>(m, "FilterConfig",
                                   "Parsed XML filter configuration (thesis 4.1.2)")
      .def_static("parse", &filter::parse_filter_config, py::arg("xml"),
                  py::arg("source") = "<string>")
      .def_static("read", &filter::read_filter_config, py::arg("path"))
      .def_property_readonly("group_ids",
                             [](const filter::FilterConfig& c) {
                               std::vector<std::string> v;
                               for (const auto& g : c.groups) v.push_back(g.id);
                               return v;
                             })
      .def_property_readonly("actions", [](const filter::FilterConfig& c) {
        std::vector<std::string> v;
        for (const auto& a : c.actions) v.push_back(filter::to_string(a.type));
        return v;
      });
  m.def(
      "apply_filter",
      [](const filter::FilterConfig& cfg, const std::vector<robot::Primitive>& prims,
         OrganizedCloud& cloud, py::object depth, int threads, bool reference) {
        DepthImage d;
        const bool has_depth = !depth.is_none();
        detach_views(cloud);  // the filter compacts the channels through spare buffers
        if (has_depth)
          d = depth_from_numpy(
              depth.cast<py::array_t<float, py::array::c_style | py::array::forcecast>>());
        const auto r =
            reference
                ? filter::apply_filter_reference(cfg, prims, cloud, has_depth ? &d : nullptr)
                : filter::apply_filter(cfg, prims, cloud, has_depth ? &d : nullptr, {threads});
        py::dict out = result_dict(r);
        if (has_depth) out["depth"] = depth_to_numpy(d);
        return out;
      },
      py::arg("config"), py::arg("primitives"), py::arg("cloud"), py::arg("depth") = py::none(),
      py::arg("threads") = 0, py::arg("reference") = false,
      "Filters `cloud` in place; returns counts per action and group (and the filtered depth image "
      "if given)");
  py::class_<robot::RobotModel>(m, "RobotModel", "URDF robot for self-filtering (urdfdom + KDL)")
      .def_static("from_urdf_file", &robot::RobotModel::from_urdf_file, py::arg("path"))
      .def_property_readonly("name", &robot::RobotModel::name)
      .def_property_readonly("joint_names",
                             [](const robot::RobotModel& r) {
                               std::vector<std::string> v;
                               for (const auto& j : r.joints()) v.push_back(j.name);
                               return v;
                             })
      .def("zero_positions", &robot::RobotModel::zero_positions)
      .def(
          "link_poses",
          [](const robot::RobotModel& r, const robot::JointState& q, const Eigen::Matrix4d& X) {
            std::map<std::string, Eigen::Matrix4d> out;
            for (const auto& [k, v] : r.link_poses(q, iso(X))) out[k] = v.matrix();
            return out;
          },
          py::arg("joints"), py::arg("X_world_root") = Eigen::Matrix4d::Identity())
      .def(
          "collision_primitives",
          [](const robot::RobotModel& r, const robot::JointState& q, const Eigen::Matrix4d& X) {
            return r.collision_primitives(q, iso(X));
          },
          py::arg("joints"), py::arg("X_world_root") = Eigen::Matrix4d::Identity());
  m.def(
      "tabletop_from_plane",
      [](const OrganizedCloud& c, const Eigen::Vector3d& up) -> py::object {
        const auto t = filter::tabletop_from_plane(c, up);
        if (!t.found) return py::none();
        return py::make_tuple(t.tabletop, t.workspace, t.fit.plane.normal, t.fit.plane.d);
      },
      py::arg("cloud"), py::arg("up"), "(tabletop, workspace, plane normal, plane d) or None");
}

topology::Loop3 loop3(py::array_t<double, py::array::c_style | py::array::forcecast> a) {
  require(a.ndim() == 2 && a.shape(1) == 3, "a loop must be an N x 3 array, got shape with ",
          a.ndim(), " dimensions");
  topology::Loop3 l(static_cast<std::size_t>(a.shape(0)));
  for (std::size_t i = 0; i < l.size(); ++i)
    l[i] = Eigen::Vector3d(a.at(i, 0), a.at(i, 1), a.at(i, 2));
  return l;
}

py::array_t<double> loop_array(const std::vector<Eigen::Vector3d>& l) {
  py::array_t<double> a({static_cast<py::ssize_t>(l.size()), py::ssize_t{3}});
  for (std::size_t i = 0; i < l.size(); ++i)
    for (int k = 0; k < 3; ++k) a.mutable_at(i, k) = l[i][k];
  return a;
}

void bind_model(py::module_& m) {
  m.def(
      "writhe",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a) {
        return topology::writhe(loop3(a));
      },
      py::arg("loop"), "Exact writhe of a closed polygon (N x 3), eq. 5.21");
  m.def(
      "writhe_with_gradient",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a) {
        std::vector<Eigen::Vector3d> g;
        const double w = topology::writhe_with_gradient(loop3(a), g);
        return py::make_tuple(w, loop_array(g));
      },
      py::arg("loop"));
  m.def(
      "writhe_continued",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a, double previous) {
        std::vector<Eigen::Vector3d> g;
        const double w = topology::writhe_continued(loop3(a), previous, &g);
        return py::make_tuple(w, loop_array(g));
      },
      py::arg("loop"), py::arg("previous"),
      "O(N) writhe (Fuller's formula) continued from a previous value, with its gradient: "
      "(Wr, N x 3). Exact while the loop moves continuously without passing through itself");
  m.def(
      "writhe_mod2",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a) {
        return topology::writhe_mod2(loop3(a));
      },
      py::arg("loop"), "Writhe modulo 2, in (-1, 1], by Fuller's formula in O(N)");
  m.def(
      "linking_number",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a,
         py::array_t<double, py::array::c_style | py::array::forcecast> b) {
        return topology::linking_number(loop3(a), loop3(b));
      },
      py::arg("a"), py::arg("b"), "Gauss linking number of two closed polygons, eq. 3.2");
  m.def(
      "winding_number",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a,
         const Eigen::Vector2d& p) {
        require(a.ndim() == 2 && a.shape(1) == 2,
                "winding_number: the loop must be an N x 2 array");
        topology::Loop2 l(static_cast<std::size_t>(a.shape(0)));
        for (std::size_t i = 0; i < l.size(); ++i) l[i] = Eigen::Vector2d(a.at(i, 0), a.at(i, 1));
        return topology::winding_number(l, p);
      },
      py::arg("loop"), py::arg("point"),
      "Winding number of a planar closed polygon around a point, eq. 3.1");
  m.def(
      "arc_length",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a) {
        return topology::arc_length(loop3(a));
      },
      py::arg("loop"));
  m.def(
      "area_vector",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a) {
        return topology::area_vector(loop3(a));
      },
      py::arg("loop"), "n_p of eq. 5.24");
  m.def(
      "relative_opening_size",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> a) {
        return topology::relative_opening_size(loop3(a));
      },
      py::arg("loop"), "S of eq. 5.38");
  m.def(
      "model_experiments",
      [](int iterations) {
        std::vector<model::ExperimentResult> all{model::smoothness_experiment(iterations)};
        for (auto& r : model::entanglement_experiments(iterations)) all.push_back(std::move(r));
        py::list out;
        for (const auto& r : all) {
          py::dict d;
          d["name"] = r.name;
          d["before"] = loop_array(r.before);
          d["after"] = loop_array(r.after);
          d["writhe"] = py::make_tuple(r.writhe_before, r.writhe_after);
          d["planarity_rms_m"] = py::make_tuple(r.planarity_rms_before, r.planarity_rms_after);
          d["min_angle_rad"] = py::make_tuple(r.min_angle_before, r.min_angle_after);
          d["target_angle_rad"] = r.target_angle;
          out.append(d);
        }
        return out;
      },
      py::arg("iterations") = 200, "The ABCM constraint experiments of thesis Figures 5.2 and 5.3");
}

}  // namespace

PYBIND11_MODULE(_hemline, m) {
  m.doc() = "hemline core and io";
  m.attr("__version__") = HEMLINE_VERSION;
  // hemline's errors are ValueErrors. Messages can hold bytes of the input that are not UTF-8
  // (a file name, a description): decoded with replacement characters, never an empty error.
  static py::exception<InvalidArgument> invalid(m, "InvalidArgument", PyExc_ValueError);
  py::register_exception_translator([](std::exception_ptr p) {
    auto raise = [](PyObject* type, const char* what) {
      PyObject* msg =
          PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)), "replace");
      PyErr_SetObject(type, msg);
      Py_XDECREF(msg);
    };
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InvalidArgument& e) {
      raise(invalid.ptr(), e.what());
    } catch (const std::out_of_range& e) {  // e.g. std::stoi of a huge number
      raise(PyExc_ValueError, e.what());
    } catch (const std::overflow_error& e) {
      raise(PyExc_ValueError, e.what());
    } catch (const std::length_error& e) {  // a size no buffer can have
      raise(PyExc_ValueError, e.what());
    }
  });
  bind_filter(m);
  bind_model(m);
  bind_policy(m);
  bind_sim(m);
  bind_detect(m);
  bind_head(m);

  // ---- OrganizedCloud ----
  py::class_<OrganizedCloud>(
      m, "OrganizedCloud",
      "Point cloud: width x height points (organized) or width x 1 (unorganized); "
      "xyz in metres, NaN = invalid.")
      .def(py::init<int, int>(), py::arg("width"), py::arg("height"))
      .def_static("unorganized", &OrganizedCloud::unorganized, py::arg("n"))
      .def_static(
          "from_xyz",
          [](py::array_t<float, py::array::c_style | py::array::forcecast> a) {
            require((a.ndim() == 3 && a.shape(2) == 3) || (a.ndim() == 2 && a.shape(1) == 3),
                    "OrganizedCloud.from_xyz: array must be H x W x 3 or N x 3");
            OrganizedCloud c =
                a.ndim() == 3
                    ? OrganizedCloud(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)))
                    : OrganizedCloud::unorganized(static_cast<std::size_t>(a.shape(0)));
            std::memcpy(c.xyz().data()->data(), a.data(), c.size() * 3 * sizeof(float));
            return c;
          },
          py::arg("xyz"), "Cloud from an H x W x 3 (organized) or N x 3 (unorganized) float array.")
      .def_property_readonly("width", &OrganizedCloud::width)
      .def_property_readonly("height", &OrganizedCloud::height)
      .def_property_readonly("is_organized", &OrganizedCloud::is_organized)
      .def("__len__", &OrganizedCloud::size)
      .def("count_valid", &OrganizedCloud::count_valid)
      .def("fields", &OrganizedCloud::fields)
      .def(
          "bounds",
          [](const OrganizedCloud& c) -> py::object {
            const auto b = c.bounds();
            if (b.isEmpty()) return py::none();
            return py::make_tuple(Eigen::Vector3f(b.min()), Eigen::Vector3f(b.max()));
          },
          "(min, max) of the valid points, or None")
      .def_property(
          "xyz",
          [](py::object self) {
            auto& c = self.cast<OrganizedCloud&>();
            return view(self, c, Channel::Xyz, c.xyz().data()->data(), 3);
          },
          [](OrganizedCloud& c, py::array_t<float, py::array::c_style | py::array::forcecast> a) {
            assign(c, c.xyz().data()->data(), a, 3, "xyz");
          })
      .def_property(
          "rgb",
          [](py::object self) -> py::object {
            auto& c = self.cast<OrganizedCloud&>();
            if (!c.has_rgb()) return py::none();
            return view(self, c, Channel::Rgb, reinterpret_cast<std::uint8_t*>(c.rgb().data()), 3);
          },
          [](OrganizedCloud& c, const py::object& a_in) {
            const auto a = int_array<std::uint8_t>(a_in, "OrganizedCloud.rgb");
            if (!c.has_rgb()) {
              detach_views(c);
              c.enable_rgb();
            }
            assign(c, reinterpret_cast<std::uint8_t*>(c.rgb().data()), a, 3, "rgb");
          })
      .def_property(
          "normal",
          [](py::object self) -> py::object {
            auto& c = self.cast<OrganizedCloud&>();
            if (!c.has_normal()) return py::none();
            return view(self, c, Channel::Normal, c.normal().data()->data(), 3);
          },
          [](OrganizedCloud& c, py::array_t<float, py::array::c_style | py::array::forcecast> a) {
            if (!c.has_normal()) {
              detach_views(c);
              c.enable_normal();
            }
            assign(c, c.normal().data()->data(), a, 3, "normal");
          })
      .def_property(
          "label",
          [](py::object self) -> py::object {
            auto& c = self.cast<OrganizedCloud&>();
            if (!c.has_label()) return py::none();
            return view(self, c, Channel::Label, c.label().data(), 1);
          },
          [](OrganizedCloud& c, const py::object& a_in) {
            const auto a = int_array<std::uint32_t>(a_in, "OrganizedCloud.label");
            if (!c.has_label()) {
              detach_views(c);
              c.enable_label();
            }
            assign(c, c.label().data(), a, 1, "label");
          })
      .def_property(
          "intensity",
          [](py::object self) -> py::object {
            auto& c = self.cast<OrganizedCloud&>();
            if (!c.has_intensity()) return py::none();
            return view(self, c, Channel::Intensity, c.intensity().data(), 1);
          },
          [](OrganizedCloud& c, py::array_t<float, py::array::c_style | py::array::forcecast> a) {
            if (!c.has_intensity()) {
              detach_views(c);
              c.enable_intensity();
            }
            assign(c, c.intensity().data(), a, 1, "intensity");
          })
      .def("valid_only", &OrganizedCloud::valid_only)
      .def("__eq__", [](const OrganizedCloud& a, const OrganizedCloud& b) { return a == b; })
      .def("__repr__", [](const OrganizedCloud& c) {
        return to_message(
            "<OrganizedCloud ", c.width(), " x ", c.height(), ", ", c.count_valid(),
            " valid, fields ",
            [&] {
              std::string s;
              for (const auto& f : c.fields()) s += (s.empty() ? "" : " ") + f;
              return s;
            }(),
            ">");
      });

  // ---- Camera ----
  py::class_<Intrinsics>(m, "Intrinsics")
      .def(py::init([](int w, int h, double fx, double fy, double cx, double cy) {
             Intrinsics K{w, h, fx, fy, cx, cy};
             K.validate("Intrinsics");
             return K;
           }),
           py::arg("width") = 640, py::arg("height") = 480, py::arg("fx") = 525.0,
           py::arg("fy") = 525.0, py::arg("cx") = 319.5, py::arg("cy") = 239.5)
      .def_static("from_fov", &Intrinsics::from_fov, py::arg("width"), py::arg("height"),
                  py::arg("hfov_deg"), py::arg("vfov_deg"))
      .def_readonly("width", &Intrinsics::width)
      .def_readonly("height", &Intrinsics::height)
      .def_readonly("fx", &Intrinsics::fx)
      .def_readonly("fy", &Intrinsics::fy)
      .def_readonly("cx", &Intrinsics::cx)
      .def_readonly("cy", &Intrinsics::cy)
      .def("hfov_deg", &Intrinsics::hfov_deg)
      .def("vfov_deg", &Intrinsics::vfov_deg);

  py::class_<KinectDepthModel>(
      m, "KinectDepthModel",
      "Kinect v1 raw 11-bit value <-> metres: z = 1 / (a raw + b), 2047 = invalid")
      .def(py::init([](double a, double b) {
             KinectDepthModel k{a, b};
             k.validate("KinectDepthModel");
             return k;
           }),
           py::arg("a") = -0.0030711016, py::arg("b") = 3.3309495161)
      .def_readonly("a", &KinectDepthModel::a)
      .def_readonly("b", &KinectDepthModel::b)
      .def("raw_to_metres", &KinectDepthModel::raw_to_metres, py::arg("raw"))
      .def("metres_to_raw", &KinectDepthModel::metres_to_raw, py::arg("z_m"))
      .def("quantisation_step_m", &KinectDepthModel::quantisation_step_m, py::arg("z_m"))
      .def("to_metres",
           [](const KinectDepthModel& k,
              py::array_t<std::uint16_t, py::array::c_style | py::array::forcecast> a) {
             require(a.ndim() == 2, "raw depth must be a 2-D array");
             RawDepthImage r(static_cast<int>(a.shape(1)), static_cast<int>(a.shape(0)));
             std::memcpy(r.data(), a.data(), r.size() * 2);
             return depth_to_numpy(k.to_metres(r));
           })
      .def("to_raw", [](const KinectDepthModel& k,
                        py::array_t<float, py::array::c_style | py::array::forcecast> a) {
        const RawDepthImage r = k.to_raw(depth_from_numpy(a));
        py::array_t<std::uint16_t> out({r.height(), r.width()});
        std::memcpy(out.mutable_data(), r.data(), r.size() * 2);
        return out;
      });

  py::class_<Camera>(m, "Camera", "Pinhole camera; X_world_camera maps camera to world coordinates")
      .def(py::init([](const Intrinsics& K, const Eigen::Matrix4d& X, const std::string& parent,
                       const std::string& child) {
             return Camera(K, pose_from_matrix(X, parent, child));
           }),
           py::arg("intrinsics") = Intrinsics{},
           py::arg("X_world_camera") = Eigen::Matrix4d::Identity(), py::arg("parent") = "world",
           py::arg("frame") = "camera")
      .def_static(
          "look_at",
          [](const Intrinsics& K, const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
             const Eigen::Vector3d& up) { return Camera(K, look_at(eye, target, up)); },
          py::arg("intrinsics"), py::arg("eye"), py::arg("target"),
          py::arg("up") = Eigen::Vector3d::UnitZ())
      .def_property_readonly("intrinsics", &Camera::intrinsics)
      .def_property_readonly("X_world_camera",
                             [](const Camera& c) { return c.X_world_camera().matrix(); })
      .def("project", &Camera::project, py::arg("p_camera"))
      .def("project_world", &Camera::project_world, py::arg("p_world"))
      .def("unproject", &Camera::unproject, py::arg("u"), py::arg("v"), py::arg("z_m"))
      .def(
          "depth_to_cloud",
          [](const Camera& c, py::array_t<float, py::array::c_style | py::array::forcecast> d,
             bool in_world) { return c.depth_to_cloud(depth_from_numpy(d), in_world); },
          py::arg("depth"), py::arg("in_world") = true);

  m.def(
      "register_depth_to_color",
      [](py::array_t<float, py::array::c_style | py::array::forcecast> depth, const Camera& dc,
         const Camera& cc) {
        return depth_to_numpy(register_depth_to_color(depth_from_numpy(depth), dc, cc));
      },
      py::arg("depth"), py::arg("depth_camera"), py::arg("color_camera"));

  // ---- Frame ----
  py::class_<Frame>(m, "Frame",
                    "One observation: organized cloud (world frame), colour, depth, camera, time")
      .def(py::init<>())
      .def_property(
          "cloud", [](Frame& f) -> OrganizedCloud& { return f.cloud; },
          [](Frame& f, const OrganizedCloud& c) {
            if (&c == &f.cloud) return;
            detach_views(f.cloud);  // the old cloud's views keep its buffers
            f.cloud = c;
          },
          py::return_value_policy::reference_internal)
      .def_readwrite("camera", &Frame::camera)
      .def_readwrite("time_s", &Frame::time_s)
      .def_property(
          "color",
          [](const Frame& f) -> py::object {
            return f.color.empty() ? py::object(py::none()) : py::object(color_to_numpy(f.color));
          },
          [](Frame& f, py::object a) {
            f.color = a.is_none() ? ColorImage{} : color_from_numpy(a);
          })
      .def_property(
          "depth",
          [](const Frame& f) -> py::object {
            return f.depth.empty() ? py::object(py::none()) : py::object(depth_to_numpy(f.depth));
          },
          [](Frame& f, py::object a) {
            f.depth = a.is_none() ? DepthImage{} : depth_from_numpy(a);
          })
      .def("validate", [](const Frame& f) { f.validate("Frame"); });
  m.def(
      "make_frame",
      [](py::array_t<float, py::array::c_style | py::array::forcecast> depth, const Camera& cam,
         py::object color, double t) {
        return make_frame(depth_from_numpy(depth), cam,
                          color.is_none() ? ColorImage{} : color_from_numpy(color), t);
      },
      py::arg("depth"), py::arg("camera"), py::arg("color") = py::none(), py::arg("time_s") = 0.0);

  py::class_<sim::SyntheticScene>(m, "SyntheticScene",
                                  "Analytic table/box/sphere scene, ray-cast exactly")
      .def_static("tabletop", &sim::SyntheticScene::tabletop, py::arg("seed") = 0)
      .def_static("default_camera", &sim::SyntheticScene::default_camera)
      .def("render_frame", &sim::SyntheticScene::render_frame, py::arg("camera"),
           py::arg("time_s") = 0.0);

  // ---- io ----
  m.def(
      "read_pcd", [](const std::filesystem::path& p) { return io::read_pcd(p); }, py::arg("path"));
  m.def(
      "read_pcd_file",
      [](const std::filesystem::path& p) {
        io::PcdFile f = io::read_pcd_file(p);
        py::list fields;
        for (const auto& fl : f.header.fields)
          fields.append(py::make_tuple(fl.name, fl.size, std::string(1, fl.type), fl.count));
        py::dict h;
        h["version"] = f.header.version;
        h["fields"] = fields;
        h["encoding"] = std::string(io::to_string(f.header.encoding));
        h["ignored_fields"] = f.ignored_fields;
        h["viewpoint"] = f.header.viewpoint;
        return py::make_tuple(std::move(f.cloud), h);
      },
      py::arg("path"), "(cloud, header dict)");
  m.def(
      "write_pcd",
      [](const std::filesystem::path& p, const OrganizedCloud& c, const std::string& enc) {
        io::write_pcd(p, c, io::parse_pcd_encoding(enc));
      },
      py::arg("path"), py::arg("cloud"), py::arg("encoding") = "binary_compressed");
  m.def(
      "read_ply",
      [](const std::filesystem::path& p) {
        io::PlyFile f = io::read_ply(p);
        py::dict d = mesh_dict(f.mesh);
        d["cloud"] = std::move(f.cloud);
        d["ignored"] = f.ignored;
        return d;
      },
      py::arg("path"), "dict with 'cloud', 'vertices' (N x 3), 'triangles' (M x 3), 'ignored'");
  m.def(
      "write_ply",
      [](const std::filesystem::path& p, const OrganizedCloud& c, const std::string& enc) {
        io::write_ply(p, c, io::parse_ply_encoding(enc));
      },
      py::arg("path"), py::arg("cloud"), py::arg("encoding") = "binary");
  m.def(
      "write_ply_mesh",
      [](const std::filesystem::path& p,
         py::array_t<double, py::array::c_style | py::array::forcecast> v, const py::object& t_in,
         const std::string& enc) {
        const auto t = int_array<int>(t_in, "triangles");
        io::write_ply(p, mesh_from(v, t), io::parse_ply_encoding(enc));
      },
      py::arg("path"), py::arg("vertices"), py::arg("triangles"), py::arg("encoding") = "binary");
  m.def(
      "read_obj", [](const std::filesystem::path& p) { return mesh_dict(io::read_obj(p)); },
      py::arg("path"), "dict with 'vertices' (N x 3 float64) and 'triangles' (M x 3 int32)");
  m.def(
      "write_obj",
      [](const std::filesystem::path& p,
         py::array_t<double, py::array::c_style | py::array::forcecast> v, const py::object& t_in) {
        const auto t = int_array<int>(t_in, "triangles");
        io::write_obj(p, mesh_from(v, t));
      },
      py::arg("path"), py::arg("vertices"), py::arg("triangles"));
  m.attr("DEPTH_SCALE_MM") = io::kDepthScaleMillimetre;
  m.attr("DEPTH_SCALE_TUM") = io::kDepthScaleTum;
  m.def(
      "read_depth_png",
      [](const std::filesystem::path& p, double s) {
        return depth_to_numpy(io::read_depth_png(p, s));
      },
      py::arg("path"), py::arg("metres_per_unit") = io::kDepthScaleMillimetre);
  m.def(
      "write_depth_png",
      [](const std::filesystem::path& p,
         py::array_t<float, py::array::c_style | py::array::forcecast> d,
         double s) { io::write_depth_png(p, depth_from_numpy(d), s); },
      py::arg("path"), py::arg("depth"), py::arg("metres_per_unit") = io::kDepthScaleMillimetre);
  m.def(
      "read_color_image",
      [](const std::filesystem::path& p) { return color_to_numpy(io::read_color_image(p)); },
      py::arg("path"));
  m.def(
      "write_color_png",
      [](const std::filesystem::path& p, const py::object& c_in) {
        const auto c = int_array<std::uint8_t>(c_in, "image");
        io::write_color_png(p, color_from_numpy(c));
      },
      py::arg("path"), py::arg("image"));
  m.def("read_camera_json", &io::read_camera_json, py::arg("path"));
  m.def("write_camera_json", &io::write_camera_json, py::arg("path"), py::arg("camera"));
  m.def(
      "read_rgbd_frame",
      [](const std::filesystem::path& depth, const Camera& cam, double scale,
         std::optional<std::filesystem::path> color, double t) {
        return io::read_rgbd_frame(depth, cam, scale, color.value_or(std::filesystem::path{}), t);
      },
      py::arg("depth_png"), py::arg("camera"),
      py::arg("metres_per_unit") = io::kDepthScaleMillimetre, py::arg("color") = py::none(),
      py::arg("time_s") = 0.0);

  py::class_<io::SequenceReader>(m, "SequenceReader", "A recorded sequence directory")
      .def(py::init<const std::filesystem::path&>(), py::arg("dir"))
      .def("__len__", &io::SequenceReader::size)
      .def("__getitem__",
           [](const io::SequenceReader& r, long long i) {
             const auto n = static_cast<long long>(r.size());
             if (i < 0) i += n;
             if (i < 0 || i >= n)
               throw py::index_error(to_message("frame ", i, " out of range (", n, " frames)"));
             return r.frame(static_cast<std::size_t>(i));
           })
      .def_property_readonly("camera", &io::SequenceReader::camera)
      .def("time_s", [](const io::SequenceReader& r, std::size_t i) { return r.entry(i).time_s; })
      .def("meta_json",
           [](const io::SequenceReader& r, std::size_t i) { return r.entry(i).meta_json; });
  py::class_<io::SequenceWriter>(m, "SequenceWriter")
      .def(py::init<const std::filesystem::path&, const Camera&, bool>(), py::arg("dir"),
           py::arg("camera"), py::arg("resume") = false)
      .def("append", &io::SequenceWriter::append, py::arg("frame"), py::arg("meta_json") = "{}")
      .def("__len__", &io::SequenceWriter::size);
}
