// pybind11 bindings of the cloth simulator (module sim): garments with labelled openings, boundary
// loops of any mesh, and an XPBD cloth scene to step from Python.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <cstring>

#include "convert.hpp"
#include "hemline/core/error.hpp"
#include "hemline/sim/cloth.hpp"
#include "hemline/sim/garment.hpp"
#include "hemline/sim/mesh_topology.hpp"
#include "hemline/sim/script.hpp"
#include "hemline/sim/workcell.hpp"
#include "hemline/task/cap_trial.hpp"

using namespace hemline;

namespace {

py::dict garment_dict(const sim::Garment& g) {
  py::dict d = mesh_dict(g.mesh);
  d["kind"] = g.kind;
  py::dict openings;
  for (const auto& o : g.openings) openings[py::str(o.name)] = o.loop;
  d["openings"] = openings;
  d["skeleton_center"] = g.skeleton.center;
  d["skeleton_ends"] = g.skeleton.ends;
  return d;
}

py::array_t<double> points(const std::vector<Eigen::Vector3d>& x) {
  py::array_t<double> a({static_cast<py::ssize_t>(x.size()), py::ssize_t{3}});
  for (std::size_t i = 0; i < x.size(); ++i)
    for (int k = 0; k < 3; ++k) a.mutable_at(i, k) = x[i][k];
  return a;
}

Eigen::Isometry3d at(const Eigen::Vector3d& p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.translation() = p;
  return T;
}

template <class T, class S = T>
py::array_t<S> image_array(const Image<T>& im, int channels = 1) {
  std::vector<py::ssize_t> shape{im.height(), im.width()};
  if (channels > 1) shape.push_back(channels);
  py::array_t<S> a(shape);
  std::memcpy(a.mutable_data(), im.data(), im.size() * sizeof(T));
  return a;
}

py::dict capture_dict(const sim::KinectCapture& c) {
  py::dict d;
  d["frame"] = c.frame;
  d["depth"] = image_array(c.frame.depth);
  d["color"] = image_array<Rgb8, std::uint8_t>(c.frame.color, 3);
  d["raw"] = image_array(c.raw);
  d["ideal_depth"] = image_array(c.truth.depth);
  d["object_id"] = image_array(c.truth.object_id);
  d["element_id"] = image_array(c.truth.element_id);
  d["part_id"] = image_array(c.truth.part_id);
  d["shadow"] = image_array(c.shadow);
  return d;
}

sim::SceneDescription scene_from(const std::string& scene) {
  return scene.empty() ? sim::default_scene() : sim::read_scene(scene);
}

}  // namespace

void bind_sim(py::module_& m) {
  py::class_<sim::Workcell>(m, "Workcell",
                            "The simulated workcell: table, objects, candy, garments, the "
                            "bimanual robot and the virtual Kinect v1")
      .def(py::init([](const std::string& scene, std::uint64_t seed) {
             return std::make_unique<sim::Workcell>(scene_from(scene), seed);
           }),
           py::arg("scene") = "", py::arg("seed") = 0,
           "scene: a scene JSON file, or empty for the built-in scene")
      .def("reset", &sim::Workcell::reset, py::arg("seed"))
      .def("step", &sim::Workcell::step, py::arg("dt"))
      .def("settle_motions", &sim::Workcell::settle_motions, py::arg("max_s") = 30.0)
      .def_property_readonly("time", &sim::Workcell::time)
      .def_property_readonly("object_names", &sim::Workcell::object_names)
      .def("state_json", &sim::Workcell::state_json)
      .def(
          "capture",
          [](const sim::Workcell& w, std::uint64_t seed) {
            sim::KinectCapture c;
            w.capture(seed, c);
            return capture_dict(c);
          },
          py::arg("seed") = 0,
          "A Kinect frame: {frame, depth, color, raw, ideal_depth, object_id, element_id, "
          "part_id, shadow}")
      .def_property_readonly("camera", [](const sim::Workcell& w) { return w.kinect().camera(); })
      .def(
          "garment_point",
          [](const sim::Workcell& w, const std::string& g, const std::string& o) {
            return w.garment_point(g, o);
          },
          py::arg("garment"), py::arg("opening") = "")
      .def(
          "garment_positions",
          [](const sim::Workcell& w, const std::string& g) {
            return points(w.garment(g).cloth->positions());
          },
          py::arg("garment"))
      .def(
          "move_hand",
          [](sim::Workcell& w, const std::string& hand, const Eigen::Vector3d& p,
             const Eigen::Vector3d& approach, const Eigen::Vector3d& orientation, double dur) {
            const robot::MotionResult r = w.robot().move_hand(
                robot::parse_hand(hand), robot::grasp_pose(p, approach, orientation), dur);
            return py::make_tuple(r.accepted, r.message);
          },
          py::arg("hand"), py::arg("position"), py::arg("approach") = Eigen::Vector3d(0, 0, -1),
          py::arg("orientation") = Eigen::Vector3d(1, 0, 0), py::arg("duration") = 1.0,
          "Start a straight-line hand motion; returns (accepted, message)")
      .def(
          "move_hand_free",
          [](sim::Workcell& w, const std::string& hand, const Eigen::Vector3d& p,
             const Eigen::Vector3d& approach, const Eigen::Vector3d& orientation, double dur) {
            const robot::MotionResult r = w.robot().move_hand_free(
                robot::parse_hand(hand), robot::grasp_pose(p, approach, orientation), dur);
            return py::make_tuple(r.accepted, r.message);
          },
          py::arg("hand"), py::arg("position"), py::arg("approach") = Eigen::Vector3d(0, 0, -1),
          py::arg("orientation") = Eigen::Vector3d(1, 0, 0), py::arg("duration") = 1.0,
          "Start a joint-space (free-space) hand motion; returns (accepted, message)")
      .def(
          "hand_moving",
          [](const sim::Workcell& w, const std::string& hand) {
            return w.robot().hand_moving(robot::parse_hand(hand));
          },
          py::arg("hand"))
      .def(
          "set_posture",
          [](sim::Workcell& w, const std::string& hand, const std::string& posture) {
            w.robot().set_posture(robot::parse_hand(hand), robot::parse_posture(posture));
          },
          py::arg("hand"), py::arg("posture"), "pre_grasp, grasp or post_grasp")
      .def(
          "hand_pose",
          [](const sim::Workcell& w, const std::string& hand) {
            return Eigen::Matrix4d(w.robot().hand_pose(robot::parse_hand(hand)).matrix());
          },
          py::arg("hand"))
      .def("joint_state", [](const sim::Workcell& w) { return w.robot().joint_state(); });

  m.def(
      "record_sequence",
      [](const std::string& out, const std::string& scene, const std::string& script, double fps,
         std::uint64_t seed, bool resume, int preview_every) {
        sim::Workcell cell(scene_from(scene), seed);
        sim::Script sc = script.empty() ? sim::default_pickup_script() : sim::read_script(script);
        if (fps > 0) sc.fps = fps;
        sim::RecordOptions o;
        o.seed = seed;
        o.resume = resume;
        o.preview_every = preview_every;
        const sim::RecordSummary r = sim::record_sequence(cell, sc, out, o);
        py::dict d;
        d["frames"] = r.frames;
        d["resumed"] = r.resumed;
        d["sim_time"] = r.sim_time;
        d["events"] = r.events;
        d["final_state_json"] = r.final_state_json;
        return d;
      },
      py::arg("out"), py::arg("scene") = "", py::arg("script") = "", py::arg("fps") = 0.0,
      py::arg("seed") = 0, py::arg("resume") = false, py::arg("preview_every") = 10,
      "Run a scripted episode (default: pick up the knit cap) and record it (hemline sim record)");

  m.def(
      "make_garment",
      [](const std::string& kind, double spacing, const std::map<std::string, double>& dims) {
        sim::GarmentOptions o;
        o.spacing = spacing;
        o.dims = dims;
        return garment_dict(sim::make_garment(sim::garment_kind(kind), o));
      },
      py::arg("kind"), py::arg("spacing") = 0.02, py::arg("dims") = std::map<std::string, double>{},
      "A garment sewn from its pattern: vertices, triangles, openings {name: loop}, skeleton");
  m.def(
      "boundary_loops",
      [](py::array_t<double, py::array::c_style | py::array::forcecast> v, const py::object& t_in,
         double weld) {
        const auto t = int_array<int>(t_in, "triangles");
        TriangleMesh mesh = mesh_from(v, t);
        if (weld > 0) mesh = sim::weld_vertices(mesh, weld);
        return sim::boundary_loops(mesh);
      },
      py::arg("vertices"), py::arg("triangles"), py::arg("weld_tolerance") = 0.0,
      "Boundary loops (openings) of a triangle mesh, longest first");

  m.def(
      "run_cap_on_head",
      [](double grip, double friction, double depth, double tilt) {
        task::CapTaskSettings s;
        s.grip_force = grip;
        s.friction = friction;
        s.pull_depth = depth;
        s.tilt = tilt;
        const auto e = task::run_cap_on_head(s);
        py::dict d;
        d["outcome"] = task::to_string(e.outcome);
        d["slip_time"] = e.slip_time;
        d["rim_depth"] = e.rim_depth;
        d["crown_gap"] = e.crown_gap;
        d["max_grasp_force"] = e.max_grasp_force;
        d["max_strain"] = e.max_strain;
        return d;
      },
      py::arg("grip") = 5.0, py::arg("friction") = 0.7, py::arg("depth") = 0.085,
      py::arg("tilt") = 0.5, "One episode of the cap-on-head task; outcome as in thesis 6.3");

  py::class_<sim::Cloth>(m, "Cloth", "XPBD cloth scene (thesis workcell); step it with step(dt)")
      .def(py::init([](py::array_t<double, py::array::c_style | py::array::forcecast> v,
                       const py::object& t_in, const std::string& material, int substeps,
                       bool self_collision) {
             const auto t = int_array<int>(t_in, "triangles");
             require(material == "knit" || material == "woven", "Cloth: material '", material,
                     "' is not one of knit, woven");
             const TriangleMesh mesh = mesh_from(v, t);
             sim::ClothOptions o;
             o.substeps = substeps;
             o.self_collision_distance =
                 self_collision ? sim::self_collision_distance_for(mesh) : 0.0;
             return sim::Cloth(
                 mesh, material == "knit" ? sim::knit_material() : sim::woven_material(), o);
           }),
           py::arg("vertices"), py::arg("triangles"), py::arg("material") = "knit",
           py::arg("substeps") = 8, py::arg("self_collision") = true)
      .def(
          "step",
          [](sim::Cloth& c, double dt) {
            const auto r = c.step(dt);
            py::dict d;
            d["finite"] = r.finite;
            d["max_strain"] = r.max_strain;
            d["contacts"] = r.contacts;
            return d;
          },
          py::arg("dt") = 1.0 / 240)
      .def_property_readonly("positions", [](const sim::Cloth& c) { return points(c.positions()); })
      .def_property_readonly("velocities",
                             [](const sim::Cloth& c) { return points(c.velocities()); })
      .def_property_readonly("energy", &sim::Cloth::energy)
      .def_property_readonly("max_strain", &sim::Cloth::max_strain)
      .def_property_readonly("total_mass", &sim::Cloth::total_mass)
      .def(
          "add_plane",
          [](sim::Cloth& c, const Eigen::Vector3d& n, double offset) {
            return c.add_collider(sim::PlaneShape{n, offset});
          },
          py::arg("normal"), py::arg("offset") = 0.0)
      .def(
          "add_sphere",
          [](sim::Cloth& c, const Eigen::Vector3d& center, double r) {
            return c.add_collider(sim::SphereShape{center, r});
          },
          py::arg("center"), py::arg("radius"))
      .def(
          "add_capsule",
          [](sim::Cloth& c, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double r) {
            return c.add_collider(sim::CapsuleShape{a, b, r});
          },
          py::arg("a"), py::arg("b"), py::arg("radius"))
      .def(
          "add_ellipsoid",
          [](sim::Cloth& c, const Eigen::Vector3d& center, const Eigen::Matrix3d& axes,
             const Eigen::Vector3d& radii) {
            return c.add_collider(sim::EllipsoidShape{center, axes, radii});
          },
          py::arg("center"), py::arg("axes") = Eigen::Matrix3d::Identity(), py::arg("radii"))
      .def(
          "grasp",
          [](sim::Cloth& c, const Eigen::Vector3d& p, double reach, double max_force) {
            return c.grasp(at(p), reach, max_force);
          },
          py::arg("position"), py::arg("reach"), py::arg("max_force"),
          "Attach the particles within reach; returns the grasp id or -1 if none is in reach")
      .def(
          "move_grasp",
          [](sim::Cloth& c, int id, const Eigen::Vector3d& p) { c.move_grasp(id, at(p)); },
          py::arg("id"), py::arg("position"))
      .def("release", &sim::Cloth::release, py::arg("id"))
      .def(
          "grasp_status",
          [](const sim::Cloth& c, int id) {
            const auto s = c.grasp_status(id);
            py::dict d;
            d["active"] = s.active;
            d["slipped"] = s.slipped;
            d["particles"] = s.particles;
            d["force"] = s.force;
            return d;
          },
          py::arg("id"));
}
