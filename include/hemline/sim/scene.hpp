// The workcell's scene description (thesis 1.2, 4.1.1): table, objects (styrofoam head as an
// ellipsoid or a mesh, hat stand, rod, basket, boxes, spheres), candy (small rigid spheres),
// garments, the robot and the Kinect — read from JSON with defaults for everything.
//
//   {"table": {"half_size": [0.4, 0.6], "texture": {"kind": "solid", "color": [20, 20, 20]}},
//    "kinect": {"target": [0, 0, 0], "distance": 1.1, "elevation_deg": 45, "azimuth_deg": 0,
//               "noise": true},
//    "robot": {"urdf": "data/robot/bimanual.urdf", "base": [-0.62, 0, -0.2], "yaw_deg": 0,
//              "joints": {...}, "grip_force": 10, "grasp_reach": 0.015,
//              "grasp_touched_layer": false, "finger_span": 0, "cloth_contact": ""} | false,
//    "objects": [{"name": "head", "type": "ellipsoid", "center": [..], "radii": [..]},
//                {"name": "scan", "type": "mesh", "file": "head.obj", "position": [..],
//                 "scale": 1, "yaw_deg": 0, "up": "+z", "front": "+x"},  // the file's axes that
//                 // point up and to the front (+x before the yaw); the upright mesh's
//                 // bounding-box bottom centre goes to "position", the yaw turns it about it
//                {"name": "stand", "type": "cylinder", "a": [..], "b": [..], "radius": r},
//                {"name": "rod", "type": "capsule", "a": [..], "b": [..], "radius": r},
//                {"name": "box", "type": "box", "center": [..], "size": [..], "yaw_deg": 0},
//                {"name": "ball", "type": "sphere", "center": [..], "radius": r},
//                {"name": "basket", "type": "basket", "center": [..], "size": [..],
//                 "wall": 0.006}],           // every object may have "texture"
//    "candy": {"count": 12, "radius": 0.012, "center": [..], "half_size": [..]},
//    "garments": [{"name": "cap", "kind": "knit_cap", "position": [x, y], "yaw_deg": 0,
//                  "drop_height": 0.0,
//                  "spacing": 0.01, "dims": {...}, "material": "knit" | "woven",
//                  "texture": {...}}],
//    "jitter": {"position": 0.0, "yaw_deg": 0.0},   // per reset(seed): garments and candy
//    "substeps": 8}
// Textures: {"kind": "solid" | "patches" | "stripes", "color": [r, g, b], "color2": [..],
// "scale": m, "axis": [..], "seed": n}. Relative file paths resolve against the scene file's
// directory; a path starting with "shared:" resolves against $HEMLINE_SHARED_DATA (else
// ../shared/data from the working directory). Unknown keys are errors that list the allowed ones.
// World frame: z up, the table top is z = 0, the robot stands at −x, the Kinect looks from +x.
#pragma once

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "hemline/robot/robot.hpp"
#include "hemline/sim/cloth.hpp"
#include "hemline/sim/colliders.hpp"
#include "hemline/sim/garment.hpp"
#include "hemline/sim/kinect.hpp"
#include "hemline/sim/render.hpp"

namespace hemline::sim {

struct SceneObject {
  std::string name;
  std::string type;           ///< as in the JSON
  std::vector<Shape> shapes;  ///< one (a basket: five boxes)
  Texture texture;
};

struct GarmentPlacement {
  std::string name;
  GarmentKind kind = GarmentKind::KnitCap;
  GarmentOptions options;
  ClothMaterial material;
  Eigen::Vector2d position = Eigen::Vector2d::Zero();  ///< on the table (pattern centre)
  double yaw_deg = 0;
  double drop_height = 0;  ///< m above lying flat: the garment is dropped and settles
  Texture texture =
      Texture::stripes({200, 40, 50}, {235, 225, 210}, 0.04, Eigen::Vector3d::UnitY());
};

struct CandySettings {
  int count = 0;
  double radius = 0.012;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< region the candy is dropped from
  Eigen::Vector3d half_size = Eigen::Vector3d(0.05, 0.05, 0.02);
  Texture texture = Texture::patches(0.03);
};

struct SceneDescription {
  Eigen::Vector2d table_half_size{0.4, 0.6};
  Texture table_texture = Texture::solid({22, 22, 24});  ///< plain black (thesis 4.2.3)
  KinectSettings kinect;
  Eigen::Vector3d kinect_target = Eigen::Vector3d::Zero();
  double kinect_distance = 1.1, kinect_elevation_deg = 45, kinect_azimuth_deg = 0;
  bool robot = true;
  std::filesystem::path urdf;  ///< empty: the project's data/robot/bimanual.urdf
  Eigen::Isometry3d robot_base{Eigen::Translation3d(-0.62, 0, -0.2)};  ///< behind the table
  robot::JointState robot_joints;
  double grip_force = 10.0;    ///< N per hand
  double grasp_reach = 0.015;  ///< m
  /// true: a closing hand takes only the cloth layer its pinch touches (Cloth::
  /// grasp_touched_layer), false: every particle within grasp_reach (Cloth::grasp)
  bool grasp_touched_layer = false;
  /// The fingers' span (m): a closing hand takes cloth within grasp_reach of the segment from its
  /// tool point (the fingertips) back towards the palm by this much; 0 = the tool point alone
  double finger_span = 0.0;
  /// Regex (RE2 syntax, robot::DescriptionPattern) of the robot's collision primitive names (URDF
  /// collision names, e.g. "lh_rf_2_c0") that collide with the garments; empty = none (the links
  /// pass through cloth)
  std::string cloth_contact;
  std::vector<SceneObject> objects;
  CandySettings candy;
  std::vector<GarmentPlacement> garments;
  double jitter_position = 0, jitter_yaw_deg = 0;
  int substeps = 8;
  std::string source = "<default scene>";
  /// @throws InvalidArgument naming the problem (duplicate names, bad sizes, …).
  void validate() const;
};

/// The built-in scene: black table, the robot, a knit cap spread on the table in front of it, a
/// styrofoam head (ellipsoid) on a hat stand, a rod, and a gift basket with 8 candies.
SceneDescription default_scene();
/// @throws InvalidArgument for malformed JSON, unknown keys, wrong types, unknown garment kinds
///   or object types, unreadable mesh files.
SceneDescription parse_scene(const std::string& json_text, const std::string& source,
                             const std::filesystem::path& base_dir = {});
SceneDescription read_scene(const std::filesystem::path& path);
/// The project's robot URDF (data/robot/bimanual.urdf under the source tree, or next to the
/// installed binary's share directory). @throws InvalidArgument if it cannot be found.
std::filesystem::path default_urdf();
/// Resolves "shared:REL" against $HEMLINE_SHARED_DATA or ../shared/data; other relative paths
/// against base_dir.
std::filesystem::path resolve_scene_path(const std::string& path,
                                         const std::filesystem::path& base_dir);

}  // namespace hemline::sim
