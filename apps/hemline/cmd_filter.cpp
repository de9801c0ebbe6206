// hemline filter: the semantic point-cloud filter of thesis 4.1.2 on a cloud file.
#include <fstream>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/filter/filter.hpp"
#include "hemline/filter/primitive_file.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/output.hpp"
#include "hemline/io/pcd.hpp"
#include "hemline/io/ply.hpp"
#include "hemline/robot/model.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

OrganizedCloud read_cloud(const fs::path& p) {
  const std::string e = p.extension().string();
  if (e == ".pcd") return io::read_pcd(p);
  if (e == ".ply") return io::read_ply(p).cloud;
  fail(p.string(), ": clouds are read from .pcd or .ply");
}

void write_cloud(const fs::path& p, const OrganizedCloud& c) {
  const std::string e = p.extension().string();
  if (e == ".pcd") return io::write_pcd(p, c);
  if (e == ".ply") return io::write_ply(p, c);
  fail(p.string(), ": clouds are written as .pcd or .ply");
}

double depth_scale(const std::string& s) {
  if (s == "mm") return io::kDepthScaleMillimetre;
  if (s == "tum") return io::kDepthScaleTum;
  try {
    const double v = std::stod(s);
    require(v > 0, "");
    return v;
  } catch (...) {
    fail("--depth-scale '", s, "' must be mm, tum or metres per unit (> 0)");
  }
}

}  // namespace

void add_filter(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "filter",
      "Semantic point-cloud filter (thesis 4.1.2): XML config + primitives and/or a robot URDF");
  struct Opts {
    std::string config, primitives, urdf, joints, in, out, depth_in, depth_out, depth_scale = "mm",
                                                                                json_out;
    std::string robot_pose;
    int threads = 0;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--config", o->config, "Filter configuration (XML, thesis Listings 4.1/4.2)")
      ->required();
  cmd->add_option("--primitives", o->primitives, "Primitives file (JSON or XML)");
  cmd->add_option("--urdf", o->urdf, "Robot URDF: one primitive per collision geometry");
  cmd->add_option("--joints", o->joints, "Joint positions JSON for --urdf ({\"joints\": {...}})");
  cmd->add_option("--robot-pose", o->robot_pose,
                  "Pose of the URDF root in the cloud's frame: x,y,z,qx,qy,qz,qw");
  cmd->add_option("IN", o->in, "Input cloud (.pcd or .ply)")->required();
  cmd->add_option("OUT", o->out, "Output cloud (.pcd or .ply)")->required();
  cmd->add_option("--depth-in", o->depth_in,
                  "Source depth PNG for <filterdepthimg> (default: the z values of an organized "
                  "camera-frame cloud)");
  cmd->add_option("--depth-out", o->depth_out,
                  "Write the (filtered) source depth image here (16-bit PNG)");
  cmd->add_option("--depth-scale", o->depth_scale,
                  "Depth PNG units: mm (default), tum or metres per unit");
  cmd->add_option("--json", o->json_out, "Write the result (counts per action and group) as JSON");
  cmd->add_option("--threads", o->threads, "Threads (default: all cores)");
  cmd->callback([o] {
    require(!o->primitives.empty() || !o->urdf.empty(), "filter: give --primitives and/or --urdf");
    require(o->urdf.empty() == o->joints.empty(), "filter: --urdf and --joints go together");
    // Every output checked before anything is read or written (OUT may be IN): a bad output
    // path fails here, and the outputs are written with IN last, each atomically.
    io::check_output_path(o->out);
    if (!o->depth_out.empty()) io::check_output_path(o->depth_out);
    if (!o->json_out.empty()) io::check_output_path(o->json_out);
    const filter::FilterConfig cfg = filter::read_filter_config(o->config);
    std::vector<robot::Primitive> prims;
    if (!o->primitives.empty()) prims = filter::read_primitives(o->primitives);
    if (!o->urdf.empty()) {
      const auto robot = robot::RobotModel::from_urdf_file(o->urdf);
      Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
      if (!o->robot_pose.empty()) {
        std::vector<double> v;
        std::stringstream ss(o->robot_pose);
        for (std::string t; std::getline(ss, t, ',');) {
          try {
            std::size_t used = 0;
            v.push_back(std::stod(t, &used));
            require(used == t.size(), "");
          } catch (...) {
            fail("--robot-pose: '", t, "' is not a number");
          }
        }
        require(v.size() == 7,
                "--robot-pose needs 7 comma-separated numbers x,y,z,qx,qy,qz,qw, got ", v.size());
        const Eigen::Quaterniond q(v[6], v[3], v[4], v[5]);
        require(std::abs(q.norm() - 1) < 1e-6, "--robot-pose: the quaternion must have unit norm");
        X.linear() = q.toRotationMatrix();
        X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
      }
      const auto rp = robot.collision_primitives(robot::read_joint_positions(o->joints, robot), X);
      prims.insert(prims.end(), rp.begin(), rp.end());
    }
    OrganizedCloud cloud = read_cloud(o->in);
    DepthImage depth;
    const bool want_depth = !o->depth_out.empty() || !o->depth_in.empty();
    if (want_depth) {
      if (!o->depth_in.empty()) {
        depth = io::read_depth_png(o->depth_in, depth_scale(o->depth_scale));
      } else {
        require(cloud.is_organized(), o->in,
                ": --depth-out without --depth-in needs an organized cloud");
        depth = DepthImage(cloud.width(), cloud.height(), std::numeric_limits<float>::quiet_NaN());
        for (std::size_t i = 0; i < cloud.size(); ++i)
          if (cloud.is_valid(i)) depth.pixels()[i] = cloud.xyz()[i].z();
      }
    }
    const auto r =
        filter::apply_filter(cfg, prims, cloud, want_depth ? &depth : nullptr, {o->threads});
    if (!o->depth_out.empty())
      io::write_depth_png(o->depth_out, depth, depth_scale(o->depth_scale));
    json j{{"input_points", r.input_points},
           {"output_points", r.output_points},
           {"organized_output", r.organized_output},
           {"primitives", prims.size()},
           {"unmatched_primitives", r.unmatched_primitives}};
    for (const auto& a : r.actions)
      j["actions"].push_back({{"action", a.action}, {"line", a.line}, {"points", a.points}});
    for (std::size_t g = 0; g < r.group_ids.size(); ++g)
      j["groups"][r.group_ids[g]] = r.points_per_group[g];
    if (!o->json_out.empty()) io::write_file_atomic(o->json_out, j.dump(2) + "\n");
    write_cloud(o->out, cloud);  // last: OUT may be the input
    std::cout << "filter: " << r.input_points << " -> " << r.output_points << " points ("
              << (r.organized_output ? "organized" : "unorganized") << "), " << prims.size()
              << " primitives\n";
    for (const auto& a : r.actions)
      std::cout << "  <" << a.action << "> (line " << a.line << "): " << a.points << " points\n";
    for (std::size_t g = 0; g < r.group_ids.size(); ++g)
      std::cout << "  group " << r.group_ids[g] << ": " << r.points_per_group[g]
                << " points inside\n";
    if (!r.unmatched_primitives.empty())
      std::cout << "  primitives in no group: " << r.unmatched_primitives.size() << "\n";
    std::cout << "wrote " << o->out << "\n";
  });
}

}  // namespace hemline::cli
