// The simulated bimanual workcell (thesis 1.2, 4.1.1): a scene (scene.hpp) with XPBD garments,
// rigid candy, static objects, the robot (robot.hpp) and the virtual Kinect (kinect.hpp).
//
// Each step(dt) runs in control steps of at most 1/240 s: the robot's motions advance, hands
// whose posture holds grasp the cloth at their tool frame (every garment particle within
// grasp_reach; holding force limited by grip_force) and the held particles follow the hand, the
// garments step (colliders: table, floor, objects), the candy steps (spheres against the
// colliders and each other). The robot's links do not collide with the cloth or the candy (only
// grasps couple them) — a documented simplification — except the collision primitives named by
// the scene's robot.cloth_contact regex (e.g. the ring and little fingers that push a held
// garment round, thesis 4.3.1): those are kinematic colliders of every garment, moved with the
// arm and the fingers every control step.
//
// Ground-truth object ids: 1 table, 2 floor, 3 robot, then the objects, "candy", then the
// garments in scene order (object_names()).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "hemline/sim/robot.hpp"
#include "hemline/sim/scene.hpp"

namespace hemline::sim {

struct GarmentState {
  std::string name;
  Garment garment;  ///< rest shape, openings, skeleton (as placed on the table)
  std::unique_ptr<Cloth> cloth;
  std::uint32_t object_id = 0;
  Texture texture;
  std::vector<std::uint32_t> part_ids;  ///< per particle: opening index + 1, or 0
};

/// A robot collision primitive as a shape (the robot's render mesh, its cloth colliders);
/// nullopt for half-spaces (no surface).
std::optional<Shape> primitive_shape(const robot::Primitive& p);

class Workcell {
 public:
  /// The control step (s): step(dt) runs in steps of at most this.
  static constexpr double kControlStep = 1.0 / 240;
  /// Builds the scene and calls reset(seed). @throws InvalidArgument for an invalid scene.
  explicit Workcell(SceneDescription scene, std::uint64_t seed = 0);
  /// Restores the initial state: garments spread flat on the table (jittered by the seed),
  /// candy dropped above its region (random by the seed), the robot at its start posture, time 0.
  void reset(std::uint64_t seed);
  /// Advances the simulation. @throws InvalidArgument if dt ≤ 0 or not finite.
  void step(double dt);
  /// Steps until no hand is moving (or max_s passed); returns the time taken.
  double settle_motions(double max_s = 30.0);

  double time() const { return time_; }
  const SceneDescription& scene() const { return scene_; }
  bool has_robot() const { return robot_ != nullptr; }
  /// @throws InvalidArgument if the scene has no robot.
  SimRobot& robot();
  const SimRobot& robot() const;
  const std::vector<GarmentState>& garments() const { return garments_; }
  /// @throws InvalidArgument naming the garments if there is none called `name`.
  const GarmentState& garment(const std::string& name) const;
  /// A point of a garment now: the centroid of an opening's particles (opening = its name), or
  /// of all particles (opening empty). @throws InvalidArgument for unknown names.
  Eigen::Vector3d garment_point(const std::string& name, const std::string& opening = {}) const;
  const std::vector<Eigen::Vector3d>& candy_positions() const { return candy_x_; }
  /// Object names by id (index = id; names()[0] = "nothing").
  const std::vector<std::string>& object_names() const { return names_; }
  /// Garment grasps per hand: (garment index, grasp id).
  struct HeldGrasp {
    int garment = -1, grasp = -1;
  };
  const std::vector<HeldGrasp>& grasps(robot::Hand hand) const;

  /// Everything the camera can see, posed now.
  RenderScene render_scene() const;
  const VirtualKinect& kinect() const { return *kinect_; }
  /// One Kinect frame now (noise seeded by `seed`), time stamped with time().
  void capture(std::uint64_t seed, KinectCapture& out) const;
  /// The state as JSON (time, object ids, joint state, hand poses and postures, grasps with
  /// their forces, garment openings' centroids, candy positions).
  std::string state_json() const;

 private:
  void build_static();
  void step_candy(double h);
  void update_grasps();
  void move_contact_links();
  RenderMesh robot_mesh() const;  ///< the robot's collision primitives, posed
  RenderMesh candy_mesh() const;  ///< every candy, element id = candy index + 1
  SceneDescription scene_;
  std::unique_ptr<VirtualKinect> kinect_;
  std::unique_ptr<SimRobot> robot_;
  std::vector<Shape> colliders_;  ///< table, floor, objects
  std::vector<std::uint32_t> collider_id_;
  std::vector<GarmentState> garments_;
  std::vector<Eigen::Vector3d> candy_x_, candy_v_;
  std::vector<std::string> names_;
  std::uint32_t candy_id_ = 0;
  RenderScene static_meshes_;                ///< table, floor, objects (posed once)
  int robot_closed_ = 0, candy_closed_ = 0;  ///< RenderMesh::closed of their meshes
  std::array<std::vector<HeldGrasp>, 2> held_;
  std::array<bool, 2> holding_{false, false};
  /// The robot primitives that collide with the garments (indices into
  /// collision_primitives()), their poses at the last control step, and their collider index
  /// in every garment's cloth (the same in each: added after the static colliders).
  std::vector<std::size_t> contact_links_;
  std::vector<Eigen::Isometry3d> contact_pose_;
  int contact_collider0_ = 0;
  double time_ = 0;
};

}  // namespace hemline::sim
