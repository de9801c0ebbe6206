#include "hemline/robot/model.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/frames.hpp>
#include <kdl/tree.hpp>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <pugixml.hpp>
#include <random>
#include <set>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/io/json.hpp"
#include "hemline/io/obj.hpp"
#include "hemline/io/ply.hpp"

namespace hemline::robot {

namespace {

// urdfdom reports through console_bridge (to stderr by default). Its messages are collected per
// thread for hemline's own error message instead: the CLI's one line on stderr stays one line.
class CaptureOutput : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_WARN) return;
    std::string& b = buffer();
    if (!b.empty()) b += "; ";
    b += text;
  }
  static std::string& buffer() {
    thread_local std::string b;
    return b;
  }
};

urdf::ModelInterfaceSharedPtr parse_urdf_quietly(const std::string& xml, std::string& log) {
  static CaptureOutput handler;
  static std::once_flag once;
  std::call_once(once, [] { console_bridge::useOutputHandler(&handler); });
  CaptureOutput::buffer().clear();
  urdf::ModelInterfaceSharedPtr m = urdf::parseURDF(xml);
  log = CaptureOutput::buffer();
  CaptureOutput::buffer().clear();
  return m;
}

struct Collision {
  std::string link, description;
  PrimitiveType type;
  Eigen::Isometry3d X_link_geom;
  Eigen::Vector3d extents;
};

Eigen::Isometry3d to_eigen(const urdf::Pose& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return X;
}

KDL::Frame to_kdl(const urdf::Pose& p) {
  return KDL::Frame(
      KDL::Rotation::Quaternion(p.rotation.x, p.rotation.y, p.rotation.z, p.rotation.w),
      KDL::Vector(p.position.x, p.position.y, p.position.z));
}

Eigen::Isometry3d to_eigen(const KDL::Frame& f) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) X.linear()(r, c) = f.M(r, c);
    X.translation()[r] = f.p[r];
  }
  return X;
}

// Oriented bounding box of mesh vertices by PCA: pose of the box centre and full extents.
void mesh_obb(const std::vector<Eigen::Vector3d>& v, Eigen::Isometry3d& X, Eigen::Vector3d& ext) {
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : v) mean += p;
  mean /= static_cast<double>(v.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : v) C += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  Eigen::Matrix3d R = es.eigenvectors();
  if (R.determinant() < 0) R.col(0) = -R.col(0);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& p : v) {
    const Eigen::Vector3d q = R.transpose() * (p - mean);
    lo = lo.cwiseMin(q);
    hi = hi.cwiseMax(q);
  }
  X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = mean + R * (0.5 * (lo + hi));
  ext = (hi - lo).cwiseMax(Eigen::Vector3d::Constant(1e-6));
}

}  // namespace

struct RobotModel::Impl {
  std::string name, root, source;
  KDL::Tree tree;
  std::vector<JointInfo> joints;
  std::map<std::string, std::size_t> joint_index;  // name → position in `joints`
  std::map<std::string, unsigned> kdl_index;       // name → KDL q index
  std::vector<Collision> collisions;
  std::vector<std::string> links;
};

RobotModel::RobotModel() : impl_(std::make_unique<Impl>()) {}
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::~RobotModel() = default;

RobotModel RobotModel::from_urdf_file(const std::filesystem::path& path) {
  const std::string text_ = io::strict::read_text_file(path, "URDF");
  return from_urdf_string(text_, path.string(), path.parent_path());
}

RobotModel RobotModel::from_urdf_string(const std::string& xml, const std::string& src,
                                        const std::filesystem::path& base_dir) {
  // 1. Capsules: urdfdom does not know them; replace by cylinders and remember which.
  pugi::xml_document doc;
  const auto pr = doc.load_buffer(xml.data(), xml.size());
  require(pr, src, ": malformed XML at byte ", pr.offset, ": ", pr.description());
  std::set<std::pair<std::string, std::size_t>> capsules;  // (link, collision index)
  std::map<std::pair<std::string, std::size_t>, std::pair<double, double>> capsule_dims;
  for (auto l : doc.child("robot").children("link")) {
    std::size_t k = 0;
    for (auto c : l.children("collision")) {
      auto g = c.child("geometry");
      if (auto cap = g.child("capsule")) {
        const double r = cap.attribute("radius").as_double(-1),
                     len = cap.attribute("length").as_double(-1);
        require(r > 0 && len >= 0, src, ": link '", l.attribute("name").value(), "' collision ", k,
                ": capsule needs radius > 0 and length >= 0");
        capsules.insert({l.attribute("name").value(), k});
        capsule_dims[{l.attribute("name").value(), k}] = {r, len};
        cap.set_name("cylinder");
      }
      ++k;
    }
  }
  // What the file declares, to check that urdfdom kept all of it (it drops a collision with a
  // NaN size and a subtree behind a kinematic loop, saying so only on stderr).
  std::map<std::string, std::size_t> declared_collisions;
  std::size_t declared_links = 0, declared_joints = 0;
  for (auto l : doc.child("robot").children("link")) {
    ++declared_links;
    std::size_t n = 0;
    for (auto c : l.children("collision")) n += c ? 1 : 0;
    declared_collisions[l.attribute("name").value()] = n;
  }
  for (auto j : doc.child("robot").children("joint")) declared_joints += j ? 1 : 0;
  std::ostringstream patched;
  doc.save(patched);
  // 2. urdfdom (its console output captured, for the error message).
  const std::string text = patched.str();
  std::string log;
  const urdf::ModelInterfaceSharedPtr model = parse_urdf_quietly(text, log);
  require(model != nullptr, src, ": not a valid URDF (urdfdom: ", log.empty() ? "no reason" : log,
          ")");
  RobotModel m;
  Impl& I = *m.impl_;
  I.name = model->getName();
  I.source = src;
  const urdf::LinkConstSharedPtr root = model->getRoot();
  require(root != nullptr, src, ": URDF has no root link");
  I.root = root->name;
  // 3. KDL tree, depth-first from the root.
  I.tree = KDL::Tree(I.root);
  std::vector<urdf::LinkConstSharedPtr> stack{root};
  while (!stack.empty()) {
    const auto l = stack.back();
    stack.pop_back();
    I.links.push_back(l->name);
    for (const auto& child : l->child_links) {
      const auto& j = child->parent_joint;
      const KDL::Frame F = to_kdl(j->parent_to_joint_origin_transform);
      const KDL::Vector axis(j->axis.x, j->axis.y, j->axis.z);
      KDL::Joint kj(j->name, KDL::Joint::Fixed);
      switch (j->type) {
        case urdf::Joint::REVOLUTE:
        case urdf::Joint::CONTINUOUS:
          kj = KDL::Joint(j->name, F.p, F.M * axis, KDL::Joint::RotAxis);
          break;
        case urdf::Joint::PRISMATIC:
          kj = KDL::Joint(j->name, F.p, F.M * axis, KDL::Joint::TransAxis);
          break;
        case urdf::Joint::FIXED:
          break;
        default:
          fail(src, ": joint '", j->name,
               "' has a type hemline does not support (floating/planar)");
      }
      require(I.tree.addSegment(KDL::Segment(child->name, kj, F), l->name), src,
              ": cannot attach link '", child->name, "'");
      if (j->type != urdf::Joint::FIXED) {
        JointInfo info{j->name, -1e300, 1e300};
        if (j->type != urdf::Joint::CONTINUOUS && j->limits) {
          info.lower = j->limits->lower;
          info.upper = j->limits->upper;
        }
        I.joint_index[j->name] = I.joints.size();
        I.joints.push_back(info);
      }
      stack.push_back(child);
    }
  }
  for (const auto& [name, seg] : I.tree.getSegments()) {
    const auto& kj = seg.segment.getJoint();
    if (kj.getType() != KDL::Joint::Fixed) I.kdl_index[kj.getName()] = GetTreeElementQNr(seg);
  }
  require(I.links.size() == declared_links, src, ": ", declared_links - I.links.size(), " of its ",
          declared_links, " links are not connected to the root '", I.root,
          "' (a kinematic loop, a link with two parents, or a second root)",
          log.empty() ? "" : "; urdfdom: " + log);
  require(I.links.size() == declared_joints + 1, src, ": ", declared_joints, " joints for ",
          I.links.size(),
          " connected links (a tree has one fewer); a joint "
          "closes a loop or names a missing link",
          log.empty() ? "" : "; urdfdom: " + log);
  // 4. Collision geometries.
  for (const auto& lname : I.links) {
    const auto l = model->getLink(lname);
    require(l->collision_array.size() == declared_collisions[lname], src, ": link '", lname,
            "' declares ", declared_collisions[lname], " collision geometries but ",
            l->collision_array.size(), " could be read (a value that is not a finite number?)",
            log.empty() ? "" : "; urdfdom: " + log);
    for (std::size_t k = 0; k < l->collision_array.size(); ++k) {
      const auto& c = l->collision_array[k];
      Collision col;
      col.link = lname;
      col.description = c->name.empty() ? to_message(lname, "_c", k) : c->name;
      col.X_link_geom = to_eigen(c->origin);
      require(col.X_link_geom.matrix().allFinite(), src, ": link '", lname, "' collision ", k,
              ": its origin is not finite");
      const auto& g = c->geometry;
      require(g != nullptr, src, ": link '", lname, "' collision ", k, " has no geometry");
      switch (g->type) {
        case urdf::Geometry::BOX: {
          const auto& b = static_cast<const urdf::Box&>(*g);
          col.type = PrimitiveType::kBox;
          col.extents = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& s = static_cast<const urdf::Sphere&>(*g);
          col.type = PrimitiveType::kEllipsoid;
          col.extents = Eigen::Vector3d::Constant(2 * s.radius);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cy = static_cast<const urdf::Cylinder&>(*g);
          if (capsules.count({lname, k})) {
            const auto [r, len] = capsule_dims.at({lname, k});
            col.type = PrimitiveType::kCapsule;
            col.extents = Eigen::Vector3d(2 * r, 2 * r, len + 2 * r);
          } else {
            col.type = PrimitiveType::kCylinder;
            col.extents = Eigen::Vector3d(2 * cy.radius, 2 * cy.radius, cy.length);
          }
          break;
        }
        case urdf::Geometry::MESH: {
          const auto& me = static_cast<const urdf::Mesh&>(*g);
          std::string f = me.filename;
          if (f.rfind("file://", 0) == 0) f = f.substr(7);
          require(
              f.rfind("package://", 0) != 0, src, ": link '", lname, "': mesh '", me.filename,
              "' uses package://, which hemline cannot resolve; use a path relative to the URDF");
          std::filesystem::path p = f;
          if (p.is_relative()) p = base_dir / p;
          const std::string ext = p.extension().string();
          TriangleMesh mesh;
          if (ext == ".obj" || ext == ".OBJ")
            mesh = io::read_obj(p);
          else if (ext == ".ply" || ext == ".PLY")
            mesh = io::read_ply(p).mesh;
          else
            fail(src, ": link '", lname, "': mesh '", p.string(), "' is not OBJ or PLY");
          require(!mesh.vertices.empty(), src, ": mesh '", p.string(), "' has no vertices");
          for (auto& v : mesh.vertices)
            v = v.cwiseProduct(Eigen::Vector3d(me.scale.x, me.scale.y, me.scale.z));
          Eigen::Isometry3d X_geom_box;
          mesh_obb(mesh.vertices, X_geom_box, col.extents);
          col.type = PrimitiveType::kBox;
          col.X_link_geom = col.X_link_geom * X_geom_box;
          break;
        }
      }
      Primitive probe{col.type, col.X_link_geom, col.extents, col.description};
      probe.validate(src);
      I.collisions.push_back(std::move(col));
    }
  }
  return m;
}

const std::string& RobotModel::name() const {
  return impl_->name;
}
const std::string& RobotModel::root_link() const {
  return impl_->root;
}
const std::vector<JointInfo>& RobotModel::joints() const {
  return impl_->joints;
}
std::size_t RobotModel::collision_count() const {
  return impl_->collisions.size();
}

JointState RobotModel::zero_positions() const {
  JointState q;
  for (const auto& j : impl_->joints) q[j.name] = std::clamp(0.0, j.lower, j.upper);
  return q;
}

std::map<std::string, Eigen::Isometry3d> RobotModel::link_poses(
    const JointState& q, const Eigen::Isometry3d& X_world_root) const {
  const Impl& I = *impl_;
  std::string allowed;
  for (const auto& j : I.joints) allowed += (allowed.empty() ? "" : ", ") + j.name;
  std::vector<double> qv(I.tree.getNrOfJoints(), 0.0);
  for (const auto& [name, value] : q) {
    const auto it = I.joint_index.find(name);
    require(it != I.joint_index.end(), I.source, ": joint '", name,
            "' is not a movable joint of the URDF; its joints: ", allowed);
    const JointInfo& j = I.joints[it->second];
    require(std::isfinite(value), I.source, ": joint '", name, "' position is not finite");
    require(value >= j.lower - 1e-9 && value <= j.upper + 1e-9, I.source, ": joint '", name,
            "' = ", value, " is outside its limits [", j.lower, ", ", j.upper, "]");
    qv[I.kdl_index.at(name)] = value;
  }
  std::string missing;
  for (const auto& j : I.joints)
    if (!q.count(j.name)) missing += (missing.empty() ? "" : ", ") + j.name;
  require(missing.empty(), I.source, ": joint positions missing for: ", missing);
  // Walk the tree from the root: X_root_child = X_root_parent · segment.pose(q_joint).
  std::map<std::string, Eigen::Isometry3d> out;
  std::vector<std::pair<KDL::SegmentMap::const_iterator, KDL::Frame>> stack{
      {I.tree.getRootSegment(), KDL::Frame::Identity()}};
  while (!stack.empty()) {
    const auto [it, F] = stack.back();
    stack.pop_back();
    out[it->first] = X_world_root * to_eigen(F);
    for (const auto& child : GetTreeElementChildren(it->second)) {
      const KDL::Segment& seg = GetTreeElementSegment(child->second);
      const double qj = seg.getJoint().getType() == KDL::Joint::Fixed
                            ? 0.0
                            : qv[GetTreeElementQNr(child->second)];
      stack.emplace_back(child, F * seg.pose(qj));
    }
  }
  return out;
}

std::vector<Primitive> RobotModel::collision_primitives(
    const JointState& q, const Eigen::Isometry3d& X_world_root) const {
  const auto poses = link_poses(q, X_world_root);
  std::vector<Primitive> out;
  out.reserve(impl_->collisions.size());
  for (const auto& c : impl_->collisions)
    out.push_back(Primitive{c.type, poses.at(c.link) * c.X_link_geom, c.extents, c.description});
  return out;
}

void IkOptions::validate(const std::string& who) const {
  require(std::isfinite(position_tolerance) && position_tolerance > 0 &&
              std::isfinite(angle_tolerance) && angle_tolerance > 0,
          who, ": IK tolerances must be > 0");
  require(max_iterations > 0 && restarts >= 0, who, ": IK needs max_iterations > 0 (got ",
          max_iterations, ") and restarts >= 0 (got ", restarts, ")");
}

std::vector<std::string> RobotModel::chain_joints(const std::string& link) const {
  const Impl& I = *impl_;
  KDL::Chain chain;
  if (!I.tree.getChain(I.root, link, chain)) {
    std::string links;
    for (const auto& l : I.links) links += (links.empty() ? "" : ", ") + l;
    fail(I.source, ": no link '", link, "'; its links: ", links);
  }
  std::vector<std::string> out;
  for (const auto& seg : chain.segments)
    if (seg.getJoint().getType() != KDL::Joint::Fixed) out.push_back(seg.getJoint().getName());
  return out;
}

Eigen::Isometry3d RobotModel::link_pose(const JointState& q, const std::string& link,
                                        const Eigen::Isometry3d& X_world_root) const {
  chain_joints(link);  // checks the link
  return link_poses(q, X_world_root).at(link);
}

IkResult RobotModel::solve_ik(const std::string& link, const Eigen::Isometry3d& X_world_link,
                              const JointState& seed, const IkOptions& opt,
                              const Eigen::Isometry3d& X_world_root) const {
  const Impl& I = *impl_;
  opt.validate(I.source + ": solve_ik");
  require(X_world_link.matrix().allFinite(), I.source, ": IK target for '", link,
          "' is not finite");
  const Eigen::Matrix3d Rt = X_world_link.linear();
  require((Rt.transpose() * Rt - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-6 &&
              Rt.determinant() > 0,
          I.source, ": IK target rotation for '", link, "' is not a rotation");
  const std::vector<std::string> names = chain_joints(link);
  link_poses(seed, X_world_root);  // validates the seed (all joints, limits)
  KDL::Chain chain;
  I.tree.getChain(I.root, link, chain);
  const int n = static_cast<int>(chain.getNrOfJoints());
  std::vector<double> lo(n), hi(n);
  for (int k = 0; k < n; ++k) {
    const JointInfo& j = I.joints[I.joint_index.at(names[k])];
    lo[k] = j.lower;
    hi[k] = j.upper;
  }
  // The target in the root frame.
  const Eigen::Isometry3d T = X_world_root.inverse() * X_world_link;
  KDL::ChainFkSolverPos_recursive fk(chain);
  KDL::ChainJntToJacSolver jac(chain);
  constexpr double w_rot = 0.2;  // m per rad
  auto error = [&](const KDL::JntArray& q, Eigen::Matrix<double, 6, 1>& e) {
    KDL::Frame F;
    fk.JntToCart(q, F);
    const Eigen::Isometry3d X = to_eigen(F);
    e.head<3>() = T.translation() - X.translation();
    const Eigen::AngleAxisd aa(T.linear() * X.linear().transpose());
    e.tail<3>() = aa.angle() * aa.axis();
  };
  auto cost = [&](const Eigen::Matrix<double, 6, 1>& e) {
    return e.head<3>().squaredNorm() + w_rot * w_rot * e.tail<3>().squaredNorm();
  };
  std::mt19937_64 rng(opt.seed);
  IkResult best;
  double best_cost = std::numeric_limits<double>::infinity();
  KDL::JntArray best_q(n);
  int iterations = 0;
  for (int attempt = 0; attempt <= opt.restarts; ++attempt) {
    KDL::JntArray q(n);
    for (int k = 0; k < n; ++k) {
      if (attempt == 0) {
        q(k) = seed.at(names[k]);
      } else {
        q(k) = std::uniform_real_distribution<double>(lo[k], hi[k])(rng);
      }
    }
    Eigen::Matrix<double, 6, 1> e;
    error(q, e);
    double c = cost(e), lambda = 1e-2;
    bool done = false;
    for (int it = 0; it < opt.max_iterations; ++it, ++iterations) {
      if (e.head<3>().norm() < opt.position_tolerance && e.tail<3>().norm() < opt.angle_tolerance) {
        done = true;
        break;
      }
      KDL::Jacobian J(n);
      jac.JntToJac(q, J);
      Eigen::MatrixXd Jw = J.data;  // 6 × n, reference point at the tip, root frame
      Jw.bottomRows<3>() *= w_rot;
      Eigen::Matrix<double, 6, 1> ew = e;
      ew.tail<3>() *= w_rot;
      bool improved = false;
      for (int tries = 0; tries < 8 && !improved; ++tries) {
        const Eigen::Matrix<double, 6, 6> A =
            Jw * Jw.transpose() + lambda * Eigen::Matrix<double, 6, 6>::Identity();
        Eigen::VectorXd dq = Jw.transpose() * A.ldlt().solve(ew);
        const double m = dq.cwiseAbs().maxCoeff();
        if (m > 0.3) dq *= 0.3 / m;
        KDL::JntArray qn(n);
        for (int k = 0; k < n; ++k) qn(k) = std::clamp(q(k) + dq(k), lo[k], hi[k]);
        Eigen::Matrix<double, 6, 1> en;
        error(qn, en);
        const double cn = cost(en);
        if (cn < c) {
          q = qn;
          e = en;
          c = cn;
          lambda = std::max(lambda * 0.3, 1e-9);
          improved = true;
        } else {
          lambda *= 10;
        }
      }
      if (!improved) break;  // a local minimum (often a joint limit)
    }
    if (c < best_cost) {
      best_cost = c;
      best_q = q;
      best.position_error = e.head<3>().norm();
      best.angle_error = e.tail<3>().norm();
    }
    if (done) break;
  }
  best.iterations = iterations;
  best.reached =
      best.position_error < opt.position_tolerance && best.angle_error < opt.angle_tolerance;
  best.q = seed;
  for (int k = 0; k < n; ++k) best.q[names[k]] = best_q(k);
  if (!best.reached)
    best.message =
        to_message(I.source, ": '", link, "' cannot reach the pose within the joint limits: best ",
                   best.position_error * 1000, " mm, ", best.angle_error * 180 / M_PI,
                   " deg off after ", opt.restarts + 1, " attempts");
  return best;
}

JointState read_joint_positions(const std::filesystem::path& path, const RobotModel& model) {
  const nlohmann::json j = io::strict::parse_json(
      io::strict::read_text_file(path, "joint positions file"), path.string());
  require(j.is_object(), path.string(), ": expected a JSON object");
  for (const auto& [k, v] : j.items())
    require(k == "joints" || k == "default_position", path.string(), ": unknown key '", k,
            "'; allowed: joints, default_position");
  require(j.contains("joints") && j.at("joints").is_object(), path.string(),
          ": 'joints' must be an object");
  JointState q;
  for (const auto& [k, v] : j.at("joints").items()) {
    require(v.is_number(), path.string(), ": joint '", k, "' must be a number");
    q[k] = v.get<double>();
  }
  if (j.contains("default_position")) {
    require(j.at("default_position").is_number(), path.string(),
            ": 'default_position' must be a number");
    const double d = j.at("default_position").get<double>();
    for (const auto& jt : model.joints())
      if (!q.count(jt.name)) q[jt.name] = d;
  }
  return q;
}

}  // namespace hemline::robot
