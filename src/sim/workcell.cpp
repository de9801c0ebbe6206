#include "hemline/sim/workcell.hpp"

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "hemline/core/error.hpp"
#include "hemline/robot/pattern.hpp"

namespace hemline::sim {
namespace {

constexpr double kTableThickness = 0.03;
constexpr double kFloorZ = -0.75;
constexpr std::uint32_t kTableId = 1, kFloorId = 2, kRobotId = 3;

int side(robot::Hand h) {
  return h == robot::Hand::Left ? 0 : 1;
}

void append(RenderMesh& into, const TriangleMesh& m) {
  const int base = static_cast<int>(into.vertices.size());
  for (const auto& v : m.vertices) into.vertices.push_back(v.cast<float>());
  for (const auto& t : m.triangles)
    into.triangles.emplace_back(t + Eigen::Vector3i::Constant(base));
}

}  // namespace

std::optional<Shape> primitive_shape(const robot::Primitive& p) {
  const Eigen::Isometry3d& X = p.X_world_primitive;
  const Eigen::Vector3d z = X.linear().col(2);
  switch (p.type) {
    case robot::PrimitiveType::kBox:
      return BoxShape{X, 0.5 * p.extents};
    case robot::PrimitiveType::kEllipsoid:
      return EllipsoidShape{X.translation(), X.linear(), 0.5 * p.extents};
    case robot::PrimitiveType::kCylinder:
      return CylinderShape{X.translation() - 0.5 * p.extents.z() * z,
                           X.translation() + 0.5 * p.extents.z() * z,
                           0.25 * (p.extents.x() + p.extents.y())};
    case robot::PrimitiveType::kCapsule: {
      const double half = 0.5 * (p.extents.z() - p.extents.x());
      return CapsuleShape{X.translation() - half * z, X.translation() + half * z,
                          0.5 * p.extents.x()};
    }
    case robot::PrimitiveType::kHalfSpace:
      return std::nullopt;
  }
  return std::nullopt;
}

Workcell::Workcell(SceneDescription scene, std::uint64_t seed) : scene_(std::move(scene)) {
  scene_.validate();
  kinect_ = std::make_unique<VirtualKinect>(
      VirtualKinect::looking_at(scene_.kinect_target, scene_.kinect_distance,
                                scene_.kinect_elevation_deg, scene_.kinect_azimuth_deg),
      scene_.kinect);
  build_static();
  reset(seed);
}

void Workcell::build_static() {
  names_ = {"nothing", "table", "floor", "robot"};
  colliders_.clear();
  collider_id_.clear();
  static_meshes_.meshes.clear();
  const Eigen::Vector2d& th = scene_.table_half_size;
  const BoxShape table{Eigen::Isometry3d(Eigen::Translation3d(0, 0, -0.5 * kTableThickness)),
                       Eigen::Vector3d(th.x(), th.y(), 0.5 * kTableThickness)};
  colliders_.emplace_back(table);
  collider_id_.push_back(kTableId);
  colliders_.emplace_back(PlaneShape{Eigen::Vector3d::UnitZ(), kFloorZ});
  collider_id_.push_back(kFloorId);
  static_meshes_.meshes.push_back(
      render_mesh(shape_mesh(table), "table", kTableId, scene_.table_texture));
  static_meshes_.meshes.push_back(
      render_mesh(shape_mesh(PlaneShape{Eigen::Vector3d::UnitZ(), kFloorZ}, 8, 4.0), "floor",
                  kFloorId, Texture::solid(Rgb8{110, 100, 90})));
  for (const auto& o : scene_.objects) {
    const auto id = static_cast<std::uint32_t>(names_.size());
    names_.push_back(o.name);
    RenderMesh rm;
    rm.name = o.name;
    rm.object_id = id;
    rm.texture = o.texture;
    for (const auto& s : o.shapes) {
      colliders_.push_back(s);
      collider_id_.push_back(id);
      append(rm, shape_mesh(s, 48));
    }
    rm.closed = closed_orientation(rm.vertices, rm.triangles);
    static_meshes_.meshes.push_back(std::move(rm));
  }
  candy_id_ = static_cast<std::uint32_t>(names_.size());
  names_.push_back("candy");
  for (const auto& g : scene_.garments) names_.push_back(g.name);
}

void Workcell::reset(std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-1, 1);
  time_ = 0;
  held_ = {};
  holding_ = {false, false};
  // Robot.
  robot_.reset();
  if (scene_.robot) {
    robot_ = std::make_unique<SimRobot>(
        SimRobot::from_urdf_file(scene_.urdf.empty() ? default_urdf() : scene_.urdf,
                                 scene_.robot_base, scene_.robot_joints));
    if (scene_.robot_joints.empty()) {
      // Home: both hands 30 cm above the table's near half, fingers down, thumbs forward.
      for (robot::Hand h : {robot::Hand::Left, robot::Hand::Right}) {
        const double y = h == robot::Hand::Left ? 0.3 : -0.3;
        robot_->place_hand(
            h, robot::grasp_pose(Eigen::Vector3d(-0.25, y, 0.3), -Eigen::Vector3d::UnitZ(),
                                 Eigen::Vector3d::UnitX()));
      }
    }
  }
  // The robot primitives that touch the cloth.
  contact_links_.clear();
  contact_pose_.clear();
  contact_collider0_ = static_cast<int>(colliders_.size());
  std::vector<Shape> contact_shapes;
  if (robot_ && !scene_.cloth_contact.empty()) {
    const robot::DescriptionPattern re(scene_.cloth_contact);
    const auto prims = robot_->collision_primitives();
    for (std::size_t k = 0; k < prims.size(); ++k) {
      if (!re.search(prims[k].description)) continue;
      const auto shape = primitive_shape(prims[k]);
      if (!shape) continue;
      contact_links_.push_back(k);
      contact_pose_.push_back(prims[k].X_world_primitive);
      contact_shapes.push_back(*shape);
    }
    require(!contact_links_.empty(), scene_.source, ": robot.cloth_contact '", scene_.cloth_contact,
            "' matches no collision primitive of the robot");
  }
  // Garments, spread flat on the table.
  garments_.clear();
  for (std::size_t gi = 0; gi < scene_.garments.size(); ++gi) {
    const GarmentPlacement& p = scene_.garments[gi];
    GarmentState st;
    st.name = p.name;
    st.garment = make_garment(p.kind, p.options);
    st.texture = p.texture;
    st.object_id = candy_id_ + 1 + static_cast<std::uint32_t>(gi);
    const double yaw_deg = p.yaw_deg + scene_.jitter_yaw_deg * U(rng);
    const Eigen::Vector2d pos =
        p.position + scene_.jitter_position * Eigen::Vector2d(U(rng), U(rng));
    const Eigen::Matrix3d R =
        Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    const Eigen::Vector3d c = st.garment.mesh.bounds().center();
    const double lift = p.options.puff + p.material.thickness + 0.002 + p.drop_height;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = R;
    X.translation() =
        Eigen::Vector3d(pos.x(), pos.y(), lift) - R * Eigen::Vector3d(c.x(), c.y(), 0);
    auto place = [&X](const Eigen::Vector3d& v) -> Eigen::Vector3d { return X * v; };
    for (auto& v : st.garment.mesh.vertices) v = place(v);
    st.garment.skeleton.center = place(st.garment.skeleton.center);
    for (auto& e : st.garment.skeleton.ends) e = place(e);
    st.part_ids.assign(st.garment.mesh.vertices.size(), 0);
    for (std::size_t k = 0; k < st.garment.openings.size(); ++k)
      for (int v : st.garment.openings[k].loop) st.part_ids[v] = static_cast<std::uint32_t>(k + 1);
    ClothOptions co;
    co.substeps = scene_.substeps;
    co.self_collision_distance = self_collision_distance_for(st.garment.mesh);
    st.cloth = std::make_unique<Cloth>(st.garment.mesh, p.material, co);
    for (const auto& s : colliders_) st.cloth->add_collider(s);
    for (const auto& s : contact_shapes) st.cloth->add_collider(s);
    garments_.push_back(std::move(st));
  }
  // Candy, dropped from its region.
  const CandySettings& cs = scene_.candy;
  candy_x_.clear();
  candy_v_.assign(cs.count, Eigen::Vector3d::Zero());
  // Non-overlapping starts (rejection sampling), so that no candy is shot out of the basket.
  for (int i = 0, tries = 0; i < cs.count; ++tries) {
    require(tries < 1000 * (cs.count + 1), scene_.source, ": ", cs.count, " candies of radius ",
            cs.radius, " do not fit into the candy region without overlapping");
    const Eigen::Vector3d p =
        cs.center + cs.half_size.cwiseProduct(Eigen::Vector3d(U(rng), U(rng), U(rng)));
    bool free = true;
    for (const auto& q : candy_x_) free = free && (p - q).norm() >= 2.05 * cs.radius;
    if (!free) continue;
    candy_x_.push_back(p);
    ++i;
  }
  // Whether the robot's and the candy's meshes are closed, once: rigid motions of their parts
  // do not change it, and the test costs milliseconds on the robot's ~14k triangles.
  auto closed = [](const RenderMesh& m) { return closed_orientation(m.vertices, m.triangles); };
  robot_closed_ = robot_ ? closed(robot_mesh()) : 0;
  candy_closed_ = candy_x_.empty() ? 0 : closed(candy_mesh());
}

SimRobot& Workcell::robot() {
  require(robot_ != nullptr, scene_.source, ": the scene has no robot");
  return *robot_;
}
const SimRobot& Workcell::robot() const {
  require(robot_ != nullptr, scene_.source, ": the scene has no robot");
  return *robot_;
}

const GarmentState& Workcell::garment(const std::string& name) const {
  std::string all;
  for (const auto& g : garments_) {
    if (g.name == name) return g;
    all += (all.empty() ? "" : ", ") + g.name;
  }
  fail(scene_.source, ": no garment '", name, "'; garments: ", all.empty() ? "(none)" : all);
}

Eigen::Vector3d Workcell::garment_point(const std::string& name, const std::string& opening) const {
  const GarmentState& g = garment(name);
  const auto& x = g.cloth->positions();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  if (opening.empty()) {
    for (const auto& p : x) sum += p;
    return sum / static_cast<double>(x.size());
  }
  std::string all;
  for (const auto& o : g.garment.openings) {
    if (o.name == opening) {
      for (int v : o.loop) sum += x[v];
      return sum / static_cast<double>(o.loop.size());
    }
    all += (all.empty() ? "" : ", ") + o.name;
  }
  fail(scene_.source, ": garment '", name, "' has no opening '", opening, "'; openings: ", all);
}

const std::vector<Workcell::HeldGrasp>& Workcell::grasps(robot::Hand hand) const {
  return held_[side(hand)];
}

void Workcell::update_grasps() {
  if (!robot_) return;
  for (robot::Hand h : {robot::Hand::Left, robot::Hand::Right}) {
    const int s = side(h);
    const bool hold = holds(robot_->posture(h));
    const Eigen::Isometry3d X = robot_->hand_pose(h);
    if (hold && !holding_[s]) {
      for (std::size_t g = 0; g < garments_.size(); ++g) {
        Cloth& c = *garments_[g].cloth;
        const int id = scene_.grasp_touched_layer
                           ? c.grasp_touched_layer(X, scene_.grasp_reach, scene_.grip_force,
                                                   scene_.finger_span)
                           : c.grasp(X, scene_.grasp_reach, scene_.grip_force, scene_.finger_span);
        if (id >= 0) held_[s].push_back({static_cast<int>(g), id});
      }
    } else if (!hold && holding_[s]) {
      for (const auto& gr : held_[s]) garments_[gr.garment].cloth->release(gr.grasp);
      held_[s].clear();
    } else if (hold) {
      for (const auto& gr : held_[s])
        if (garments_[gr.garment].cloth->grasp_status(gr.grasp).active)
          garments_[gr.garment].cloth->move_grasp(gr.grasp, X);
    }
    holding_[s] = hold;
  }
}

void Workcell::move_contact_links() {
  if (contact_links_.empty()) return;
  const auto prims = robot_->collision_primitives();
  for (std::size_t k = 0; k < contact_links_.size(); ++k) {
    const Eigen::Isometry3d& X = prims[contact_links_[k]].X_world_primitive;
    // This step's rigid motion of the primitive; the cloth spreads it over its substeps.
    Eigen::Isometry3d T = X * contact_pose_[k].inverse();
    if (!T.isApprox(Eigen::Isometry3d::Identity(), 1e-12)) {
      T.linear() = Eigen::Quaterniond(T.linear()).normalized().toRotationMatrix();
      for (auto& g : garments_) g.cloth->move_collider(contact_collider0_ + static_cast<int>(k), T);
    }
    contact_pose_[k] = X;
  }
}

void Workcell::step_candy(double h) {
  const int n = static_cast<int>(candy_x_.size());
  if (n == 0) return;
  const double r = scene_.candy.radius;
  constexpr int kSub = 4;
  const double hs = h / kSub;
  const Eigen::Vector3d g(0, 0, -9.81);
  std::vector<Eigen::Vector3d> x0(n);
  for (int sub = 0; sub < kSub; ++sub) {
    for (int i = 0; i < n; ++i) {
      x0[i] = candy_x_[i];
      candy_v_[i] += hs * g;
      candy_x_[i] += hs * candy_v_[i];
    }
    std::vector<bool> contact(n, false);
    for (int it = 0; it < 2; ++it) {
      for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j) {
          const Eigen::Vector3d d = candy_x_[j] - candy_x_[i];
          const double len = d.norm();
          if (len < 2 * r && len > 1e-12) {
            const Eigen::Vector3d c = 0.5 * (2 * r - len) * d / len;
            candy_x_[i] -= c;
            candy_x_[j] += c;
            contact[i] = contact[j] = true;
          }
        }
      for (int i = 0; i < n; ++i)
        for (const auto& s : colliders_) {
          const SurfacePoint sp = closest_surface_point(s, candy_x_[i]);
          if (sp.distance < r) {
            candy_x_[i] += (r - sp.distance) * sp.normal;
            contact[i] = true;
          }
        }
    }
    for (int i = 0; i < n; ++i) {
      candy_v_[i] = (candy_x_[i] - x0[i]) / hs;
      if (contact[i]) candy_v_[i] *= 0.9;  // contact friction and restitution-free impacts
    }
  }
}

void Workcell::step(double dt) {
  require(std::isfinite(dt) && dt > 0, "Workcell::step: dt ", dt, " must be > 0");
  double left = dt;
  while (left > 1e-12) {
    const double h = std::min(left, kControlStep);
    if (robot_) robot_->advance(h);
    move_contact_links();
    update_grasps();
    for (auto& g : garments_) g.cloth->step(h);
    step_candy(h);
    time_ += h;
    left -= h;
  }
}

double Workcell::settle_motions(double max_s) {
  const double t0 = time_;
  while (robot_ &&
         (robot_->hand_moving(robot::Hand::Left) || robot_->hand_moving(robot::Hand::Right)) &&
         time_ - t0 < max_s)
    step(kControlStep);
  return time_ - t0;
}

RenderMesh Workcell::robot_mesh() const {
  RenderMesh rm;
  rm.name = "robot";
  rm.object_id = kRobotId;
  rm.texture = Texture::solid(Rgb8{150, 155, 165});
  for (const auto& p : robot_->collision_primitives())
    if (const auto shape = primitive_shape(p)) append(rm, shape_mesh(*shape, 12));
  return rm;
}

RenderMesh Workcell::candy_mesh() const {
  RenderMesh cm;
  cm.name = "candy";
  cm.object_id = candy_id_;
  cm.texture = scene_.candy.texture;
  for (std::size_t i = 0; i < candy_x_.size(); ++i) {
    append(cm, shape_mesh(SphereShape{candy_x_[i], scene_.candy.radius}, 12));
    cm.element_ids.resize(cm.vertices.size(), static_cast<std::uint32_t>(i + 1));
  }
  return cm;
}

RenderScene Workcell::render_scene() const {
  RenderScene s = static_meshes_;
  if (robot_) {
    s.meshes.push_back(robot_mesh());
    s.meshes.back().closed = robot_closed_;
  }
  if (!candy_x_.empty()) {
    s.meshes.push_back(candy_mesh());
    s.meshes.back().closed = candy_closed_;
  }
  for (const auto& g : garments_) {
    RenderMesh gm;
    gm.name = g.name;
    gm.object_id = g.object_id;
    gm.texture = g.texture;
    const auto& x = g.cloth->positions();
    gm.vertices.reserve(x.size());
    for (const auto& p : x) gm.vertices.push_back(p.cast<float>());
    gm.triangles = g.garment.mesh.triangles;
    gm.tex_coords.reserve(x.size());
    for (const auto& p : g.garment.mesh.vertices) gm.tex_coords.push_back(p.cast<float>());
    gm.element_ids.resize(x.size());
    for (std::size_t i = 0; i < x.size(); ++i)
      gm.element_ids[i] = static_cast<std::uint32_t>(i + 1);
    gm.part_ids = g.part_ids;
    s.meshes.push_back(std::move(gm));
  }
  return s;
}

void Workcell::capture(std::uint64_t seed, KinectCapture& out) const {
  kinect_->capture(render_scene(), seed, out, time_);
}

std::string Workcell::state_json() const {
  using nlohmann::json;
  json j;
  j["time_s"] = time_;
  json objects = json::array();
  for (std::size_t i = 1; i < names_.size(); ++i)
    objects.push_back({{"id", i}, {"name", names_[i]}});
  j["objects"] = objects;
  if (robot_) {
    j["joints"] = robot_->joint_state();
    json hands = json::object();
    for (robot::Hand h : {robot::Hand::Left, robot::Hand::Right}) {
      const Eigen::Isometry3d X = robot_->hand_pose(h);
      const Eigen::Quaterniond q(X.linear());
      json grasps = json::array();
      for (const auto& gr : held_[side(h)]) {
        const GraspStatus st = garments_[gr.garment].cloth->grasp_status(gr.grasp);
        grasps.push_back({{"garment", garments_[gr.garment].name},
                          {"active", st.active},
                          {"slipped", st.slipped},
                          {"particles", st.particles},
                          {"force_n", st.force}});
      }
      hands[to_string(h)] = {
          {"position", {X.translation().x(), X.translation().y(), X.translation().z()}},
          {"quaternion_wxyz", {q.w(), q.x(), q.y(), q.z()}},
          {"posture", to_string(robot_->posture(h))},
          {"moving", robot_->hand_moving(h)},
          {"motion_error", robot_->motion_error(h)},
          {"grasps", grasps}};
    }
    j["hands"] = hands;
  }
  json garments = json::array();
  for (const auto& g : garments_) {
    json openings = json::array();
    for (const auto& o : g.garment.openings) {
      const Eigen::Vector3d c = garment_point(g.name, o.name);
      openings.push_back(
          {{"name", o.name}, {"centroid", {c.x(), c.y(), c.z()}}, {"particles", o.loop.size()}});
    }
    const Eigen::Vector3d c = garment_point(g.name);
    garments.push_back({{"name", g.name},
                        {"id", g.object_id},
                        {"centroid", {c.x(), c.y(), c.z()}},
                        {"max_strain", g.cloth->max_strain()},
                        {"openings", openings}});
  }
  j["garments"] = garments;
  json candy = json::array();
  for (const auto& c : candy_x_) candy.push_back({c.x(), c.y(), c.z()});
  j["candy"] = candy;
  return j.dump();
}

}  // namespace hemline::sim
