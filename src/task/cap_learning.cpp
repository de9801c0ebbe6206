#include "hemline/task/cap_learning.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>

#include "hemline/core/error.hpp"
#include "hemline/core/hash.hpp"
#include "hemline/head/policy_path.hpp"
#include "hemline/policy/surrogate.hpp"
#include "hemline/policy/toy.hpp"
#include "hemline/sim/cloth.hpp"
#include "hemline/sim/garment.hpp"
#include "hemline/task/head_study.hpp"

namespace hemline::task {

using nlohmann::json;

namespace {
constexpr double kPi = std::numbers::pi;
constexpr double kDt = 1.0 / 240;

bool finite_positive(double x) {
  return std::isfinite(x) && x > 0;
}
}  // namespace

const char* to_string(CapResult r) {
  switch (r) {
    case CapResult::Perfect:
      return "perfect";
    case CapResult::Successful:
      return "successful";
    case CapResult::Failed:
      return "failed";
    case CapResult::NoHead:
      return "no_head";
  }
  return "?";
}

const char* to_string(CapFailure f) {
  switch (f) {
    case CapFailure::None:
      return "none";
    case CapFailure::Slipped:
      return "slipped";
    case CapFailure::NotFirm:
      return "not_firm";
  }
  return "?";
}

const char* to_string(ContactTerm t) {
  return t == ContactTerm::PhiMean ? "phi_mean" : "measured";
}

ContactTerm parse_contact_term(const std::string& name) {
  if (name == "phi_mean") return ContactTerm::PhiMean;
  if (name == "measured") return ContactTerm::Measured;
  fail("contact term '", name, "' is not one of phi_mean, measured");
}

void CapHeadOptions::validate() const {
  const char* w = "CapHeadOptions";
  if (head != "ellipsoid") (void)head_model(head, shared_data);
  require(ellipsoid_radii.allFinite() && (ellipsoid_radii.array() > 0).all(), w,
          ": ellipsoid_radii must be > 0");
  require(finite_positive(ellipsoid_center_z) && ellipsoid_center_z > ellipsoid_radii.z(), w,
          ": ellipsoid_center_z = ", ellipsoid_center_z, " must exceed the radius c (",
          ellipsoid_radii.z(), ")");
  require(std::isfinite(x_m) && std::isfinite(y_m) && std::isfinite(yaw_deg), w,
          ": the placement must be finite");
}

void CapEpisodeOptions::validate() const {
  const char* w = "CapEpisodeOptions";
  for (const auto& [name, value] : {std::pair<const char*, double>{"spacing", spacing},
                                    {"grip_force", grip_force},
                                    {"finger_friction", finger_friction},
                                    {"grasp_reach", grasp_reach},
                                    {"delta", delta},
                                    {"hand_speed", hand_speed},
                                    {"hang_time", hang_time},
                                    {"settle_time", settle_time},
                                    {"tilt_time", tilt_time},
                                    {"min_rim_depth", min_rim_depth},
                                    {"crown_gap", crown_gap},
                                    {"contact_distance", contact_distance}})
    require(finite_positive(value), w, ": ", name, " = ", value, " must be > 0");
  require(std::isfinite(cap_friction) && cap_friction >= 0, w, ": cap_friction = ", cap_friction,
          " must be >= 0");
  require(std::isfinite(min_hand_distance) && min_hand_distance >= 0, w,
          ": min_hand_distance must be >= 0");
  require(std::isfinite(tilt) && tilt >= 0 && tilt < kPi / 2, w, ": tilt = ", tilt,
          " must be in [0, pi/2)");
  require(path_samples >= 2, w, ": path_samples = ", path_samples, " must be >= 2");
  require(fold_rows >= 1, w, ": fold_rows = ", fold_rows, " must be >= 1");
  require(std::isfinite(max_fold_share) && max_fold_share >= 0 && max_fold_share <= 1, w,
          ": max_fold_share must be in [0, 1]");
  require(std::isfinite(placement_jitter) && placement_jitter >= 0, w,
          ": placement_jitter must be >= 0");
  require(std::isfinite(c_contact) && c_contact >= 0 && c_contact <= 1, w,
          ": c_contact = ", c_contact, " must be in [0, 1]");
  require(finite_positive(r_successful) && finite_positive(r_perfect), w,
          ": r_successful and r_perfect must be > 0");
  require(substeps >= 1, w, ": substeps must be >= 1");
}

CapScene make_cap_scene(const CapHeadOptions& o, std::uint64_t seed) {
  o.validate();
  CapScene scene;
  scene.head = o.head;
  const double yaw = o.yaw_deg * kPi / 180;
  scene.face = Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
  scene.colliders.push_back(sim::PlaneShape{Eigen::Vector3d::UnitZ(), 0});  // the table
  if (o.head == "ellipsoid") {
    head::Ellipsoid e;
    e.center = Eigen::Vector3d(o.x_m, o.y_m, o.ellipsoid_center_z);
    const Eigen::Vector3d v = scene.face, w = Eigen::Vector3d::UnitZ();
    e.axes.col(0) = v.cross(w);
    e.axes.col(1) = v;
    e.axes.col(2) = w;
    e.a = o.ellipsoid_radii.x();
    e.b = o.ellipsoid_radii.y();
    e.c = o.ellipsoid_radii.z();
    scene.estimate = e;
    scene.fitted = false;
    scene.colliders.push_back(
        sim::EllipsoidShape{e.center, e.axes, Eigen::Vector3d(e.a, e.b, e.c)});
    // A neck from the table to inside the head.
    scene.colliders.push_back(
        sim::CylinderShape{Eigen::Vector3d(o.x_m, o.y_m, 0), e.center - 0.5 * e.c * w, 0.05});
    scene.crown = e.center + e.c * w;
    return scene;
  }
  HeadStudyOptions ho;
  ho.heads = {o.head};
  ho.shared_data = o.shared_data;
  ho.fit = o.fit;
  const HeadView view = head_view(ho, o.head, o.x_m, o.y_m, yaw, seed);
  scene.fitted = true;
  scene.fit_status = view.fit.status;
  scene.fit_reason = view.fit.reason;
  scene.estimate = view.fit.ellipsoid;
  scene.fit_rmsd_mm = view.fit.rmsd_m * 1e3;
  scene.colliders.push_back(sim::MeshShape{std::make_shared<const sim::MeshCollider>(view.mesh)});
  scene.crown = view.mesh.vertices.front();
  for (const auto& p : view.mesh.vertices)
    if (p.z() > scene.crown.z()) scene.crown = p;
  return scene;
}

namespace {

Eigen::Isometry3d hand_pose(const head::HandFrame& f) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear().col(0) = f.o;
  T.linear().col(1) = f.p;
  T.linear().col(2) = f.n;
  T.translation() = f.position;
  return T;
}

/// The signed distance of x from the physical head (the colliders after the table).
double head_distance(const CapScene& scene, const Eigen::Vector3d& x) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < scene.colliders.size(); ++i)
    d = std::min(d, sim::closest_surface_point(scene.colliders[i], x).distance);
  return d;
}

}  // namespace

CapPolicyEpisode run_cap_policy_episode(const CapScene& scene, const CapEpisodeOptions& o,
                                        std::span<const double> control, std::uint64_t seed,
                                        CapEpisodeTrace* trace) {
  o.validate();
  require(control.size() >= 4, "run_cap_policy_episode: ", control.size(),
          " control points, at least 4 needed");
  for (std::size_t i = 0; i < control.size(); ++i)
    require(std::isfinite(control[i]) && control[i] >= 0 && control[i] <= kPi / 2,
            "run_cap_policy_episode: control point ", i, " = ", control[i],
            " outside the head-centric limits [0, pi/2]");
  CapPolicyEpisode ep;
  if (!scene.ok()) {
    ep.result = CapResult::NoHead;
    ep.value = std::numeric_limits<double>::quiet_NaN();
    return ep;
  }
  const head::Ellipsoid& E = scene.estimate;
  const head::HandPath path = head::head_policy_path(
      E, control, o.path_samples, o.delta, head::default_frame_limit(o.min_hand_distance));
  for (const double phi : path.phi) ep.phi_mean += phi;
  ep.phi_mean /= static_cast<double>(path.phi.size());

  // The cap: pattern x → lateral, pattern y → down from the rim, the front panel (+z) towards
  // the head; its rim's middle between the hands' start points, shifted laterally by the
  // placement jitter.
  sim::GarmentOptions go;
  go.spacing = o.spacing;
  const sim::Garment cap = sim::make_garment(sim::GarmentKind::KnitCap, go);
  std::mt19937_64 rng(splitmix64(seed ^ 0xCA9u));
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  const double shift = o.placement_jitter * U(rng);
  const Eigen::Vector3d L0 = path.left.front().position, R0 = path.right.front().position;
  const Eigen::Vector3d lateral = (R0 - L0).normalized();
  const Eigen::Vector3d towards_head = E.v(), down = -E.w();
  const auto box = cap.mesh.bounds();
  const double x_mid = 0.5 * (box.min().x() + box.max().x());
  const auto& rim = cap.openings.front().loop;
  double z_far = 0;  // the far (back) panel's rim layer
  for (const int v : rim) z_far = std::min(z_far, cap.mesh.vertices[v].z());
  TriangleMesh mesh = cap.mesh;
  const Eigen::Vector3d mid = 0.5 * (L0 + R0);
  for (auto& p : mesh.vertices)
    p = mid + lateral * (p.x() - x_mid + shift) + down * p.y() + towards_head * (p.z() - z_far);
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& p : mesh.vertices) lowest = std::min(lowest, p.z());
  require(lowest > 0.01, "run_cap_policy_episode: the hanging cap reaches the table (its lowest ",
          "point at z = ", lowest, " m): head '", scene.head,
          "' stands too low for the cap hanging from the back of the head (the thesis's head stood "
          "on a base; a scan with a bust, lee_perry_smith, stands high enough)");
  sim::ClothMaterial mat = sim::knit_material();
  mat.friction_static = o.cap_friction;
  mat.friction_kinetic = 0.8 * o.cap_friction;
  sim::ClothOptions co;
  co.substeps = o.substeps;
  co.self_collision_distance = sim::self_collision_distance_for(cap.mesh);
  sim::Cloth cloth(mesh, mat, co);
  for (const auto& s : scene.colliders) cloth.add_collider(s);

  // Each hand closes on the far panel's rim where it touches it; from then on the held fabric
  // moves with the hand frame, the rim particle it closed on at Q.
  const auto& x = cloth.positions();
  const double max_force = o.grip_force * o.finger_friction;
  int grasp[2];
  for (int h = 0; h < 2; ++h) {
    const Eigen::Vector3d q = h == 0 ? L0 : R0;
    int nearest = -1;
    double best = std::numeric_limits<double>::infinity();
    for (const int v : rim) {
      if (cap.mesh.vertices[v].z() > 0) continue;  // the near panel
      const double d = (x[v] - q).norm();
      if (d < best) best = d, nearest = v;
    }
    require(nearest >= 0, "run_cap_policy_episode: internal error: a rim without a far panel");
    Eigen::Isometry3d pinch = hand_pose(h == 0 ? path.left.front() : path.right.front());
    pinch.translation() = x[nearest];
    grasp[h] = cloth.grasp_touched_layer(pinch, o.grasp_reach, max_force);
    require(grasp[h] >= 0, "run_cap_policy_episode: internal error: a hand holds nothing");
    const Eigen::Isometry3d hand = hand_pose(h == 0 ? path.left.front() : path.right.front());
    cloth.move_grasp(grasp[h], hand);
  }

  auto slipped = [&] {
    for (const int g : grasp) {
      const sim::GraspStatus st = cloth.grasp_status(g);
      ep.max_grasp_force = std::max(ep.max_grasp_force, st.force);
      if (st.slipped) return true;
    }
    return false;
  };
  auto step = [&] {
    const sim::StepReport r = cloth.step(kDt);
    require(r.finite, "run_cap_policy_episode: the simulation became non-finite");
    ep.max_strain = std::max(ep.max_strain, r.max_strain);
    ep.sim_time += kDt;
  };
  auto clearance = [&](const Eigen::Vector3d& q) {
    ep.min_hand_clearance = std::min(ep.min_hand_clearance, head_distance(scene, q));
  };
  ep.min_hand_clearance = std::numeric_limits<double>::infinity();
  ep.theta_fail = kPi;
  bool failed_early = false;
  const int hang = static_cast<int>(std::lround(o.hang_time / kDt));
  for (int k = 0; k < hang && !failed_early; ++k) {
    step();
    if (slipped()) failed_early = true, ep.theta_fail = 0;
  }
  // The path: segment i lasts as long as the faster hand needs at hand_speed.
  const double head_floor = (E.center - E.c * E.w()).dot(E.w());
  double contact_sum = 0;
  int contact_samples = 0;
  for (std::size_t i = 1; i < path.theta.size() && !failed_early; ++i) {
    const double len = std::max((path.left[i].position - path.left[i - 1].position).norm(),
                                (path.right[i].position - path.right[i - 1].position).norm());
    const int steps = std::max(1, static_cast<int>(std::ceil(len / o.hand_speed / kDt)));
    const Eigen::Isometry3d a[2] = {hand_pose(path.left[i - 1]), hand_pose(path.right[i - 1])};
    const Eigen::Isometry3d b[2] = {hand_pose(path.left[i]), hand_pose(path.right[i])};
    for (int k = 1; k <= steps && !failed_early; ++k) {
      const double t = static_cast<double>(k) / steps;
      for (int h = 0; h < 2; ++h) {
        Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
        T.translation() = (1 - t) * a[h].translation() + t * b[h].translation();
        T.linear() = Eigen::Quaterniond(a[h].linear())
                         .slerp(t, Eigen::Quaterniond(b[h].linear()))
                         .toRotationMatrix();
        cloth.move_grasp(grasp[h], T);
        clearance(T.translation());
        if (trace && k == steps) (h == 0 ? trace->left : trace->right).push_back(T.translation());
      }
      step();
      if (slipped()) {
        failed_early = true;
        ep.theta_fail = path.theta[i - 1] + t * (path.theta[i] - path.theta[i - 1]);
      }
    }
    // The contact along the path, once per path sample.
    int touching = 0;
    for (const auto& p : x)
      if (p.dot(E.w()) >= head_floor && head_distance(scene, p) <= o.contact_distance) ++touching;
    contact_sum += static_cast<double>(touching) / static_cast<double>(x.size());
    ++contact_samples;
  }
  ep.contact_share = contact_samples ? contact_sum / contact_samples : 0;
  if (trace) trace->cap_at_release = x;
  for (const int g : grasp) cloth.release(g);
  const int settle = static_cast<int>(std::lround(o.settle_time / kDt));
  for (int k = 0; k < settle; ++k) step();
  cloth.set_gravity(9.81 *
                    (std::sin(o.tilt) * scene.face - std::cos(o.tilt) * Eigen::Vector3d::UnitZ()));
  const int tilt = static_cast<int>(std::lround(o.tilt_time / kDt));
  for (int k = 0; k < tilt; ++k) step();

  // Judge on the truth.
  double rim_z = 0;
  for (const int v : rim) rim_z += x[v].z();
  rim_z /= static_cast<double>(rim.size());
  ep.rim_depth = scene.crown.z() - rim_z;
  ep.crown_gap = std::numeric_limits<double>::infinity();
  for (const auto& p : x) ep.crown_gap = std::min(ep.crown_gap, (p - scene.crown).norm());
  // Folds: a rim particle higher than the particle fold_rows rows up the pattern (same panel).
  int folded = 0;
  for (const int v : rim) {
    const Eigen::Vector3d target =
        cap.mesh.vertices[v] + Eigen::Vector3d(0, o.fold_rows * o.spacing, 0);
    int partner = -1;
    double best = std::numeric_limits<double>::infinity();
    for (int u = 0; u < static_cast<int>(cap.mesh.vertices.size()); ++u) {
      const Eigen::Vector3d& r = cap.mesh.vertices[u];
      if ((r.z() > 0) != (cap.mesh.vertices[v].z() > 0)) continue;
      const double d = (r - target).head<2>().norm();
      if (d < best) best = d, partner = u;
    }
    if (partner >= 0 && x[v].z() > x[partner].z()) ++folded;
  }
  ep.fold_share = static_cast<double>(folded) / static_cast<double>(rim.size());
  const bool firm = !failed_early && ep.rim_depth >= o.min_rim_depth && ep.crown_gap <= o.crown_gap;
  if (firm) {
    ep.result = ep.fold_share <= o.max_fold_share ? CapResult::Perfect : CapResult::Successful;
  } else {
    ep.result = CapResult::Failed;
    ep.failure = failed_early ? CapFailure::Slipped : CapFailure::NotFirm;
  }
  const double contact_term =
      o.contact_term == ContactTerm::PhiMean ? ep.phi_mean : kPi / 2 * (1 - ep.contact_share);
  ep.value = firm ? -(ep.result == CapResult::Perfect ? o.r_perfect : o.r_successful)
                  : policy::shaped_objective(contact_term, ep.theta_fail, o.c_contact);
  if (trace) {
    trace->cap = x;
    trace->rim = rim;
    trace->triangles.clear();
    for (const auto& t : cap.mesh.triangles) trace->triangles.push_back({t.x(), t.y(), t.z()});
  }
  return ep;
}

std::string to_json(const CapPolicyEpisode& e) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  return json{
      {"result", to_string(e.result)},         {"failure", to_string(e.failure)},
      {"theta_fail", num(e.theta_fail)},       {"phi_mean", num(e.phi_mean)},
      {"contact_share", num(e.contact_share)}, {"value", num(e.value)},
      {"rim_depth_m", num(e.rim_depth)},       {"crown_gap_m", num(e.crown_gap)},
      {"fold_share", num(e.fold_share)},       {"min_hand_clearance_m", num(e.min_hand_clearance)},
      {"max_strain", num(e.max_strain)},       {"max_grasp_force_n", num(e.max_grasp_force)},
      {"sim_time_s", num(e.sim_time)}}
      .dump();
}

}  // namespace hemline::task

namespace hemline::task {

void CapLearningOptions::validate() const {
  head.validate();
  episode.validate();
  policy::validate(learner);
  require(population >= 2, "CapLearningOptions: population = ", population, " must be >= 2");
  require(episode_limit >= population, "CapLearningOptions: episode_limit = ", episode_limit,
          " must be >= the population (", population, ")");
  require(evaluation_runs >= 0, "CapLearningOptions: evaluation_runs must be >= 0");
}

std::uint64_t cap_episode_seed(std::uint64_t session_seed, int k) {
  return splitmix64(session_seed * 0x100000001B3ULL + static_cast<std::uint64_t>(k));
}

CapSession run_cap_learning_session(
    const CapLearningOptions& o, std::uint64_t seed,
    const std::function<void(const CapGeneration&)>& on_generation) {
  o.validate();
  CapEpisodeOptions eo = o.episode;
  eo.c_contact = o.learner.c_contact;
  CapSession s;
  s.scene = make_cap_scene(o.head, seed);
  const int n = o.learner.control_points;
  s.policy.assign(static_cast<std::size_t>(n), o.learner.phi_init);
  if (!s.scene.ok()) return s;
  policy::CmaesOptions co;
  co.seed = seed;
  co.population = o.population;
  co.correction = o.learner.correction;
  co.bounds = policy::Bounds{policy::Vector::Zero(n), policy::Vector::Constant(n, kPi / 2)};
  policy::SurrogateCmaes es(policy::Vector::Constant(n, o.learner.phi_init), o.learner.sigma0, co,
                            o.learner.surrogate);
  // Episode seeds: the session's, then one per real episode (learning, then evaluation).
  auto episode_seed = [&](int k) { return cap_episode_seed(seed, k); };
  std::vector<double> values;
  while (s.episodes < o.episode_limit) {
    const auto& xs = es.ask();
    CapGeneration g;
    values.clear();
    int firm = 0;
    for (const auto& xv : xs) {
      if (s.episodes >= o.episode_limit) break;
      const std::vector<double> c(xv.data(), xv.data() + xv.size());
      const CapPolicyEpisode e = run_cap_policy_episode(s.scene, eo, c, episode_seed(s.episodes));
      ++s.episodes;
      firm += e.firm();
      values.push_back(e.value);
      g.control.push_back(c);
      g.episodes.push_back(e);
    }
    if (values.size() < xs.size()) break;  // the budget ended inside a generation
    es.tell(values);
    const policy::Vector m = es.mean();
    g.mean.assign(m.data(), m.data() + m.size());
    s.policy = g.mean;
    s.generations.push_back(g);
    if (on_generation) on_generation(s.generations.back());
    // The thesis's stop: more than half of a generation successful or perfect.
    if (2 * firm > static_cast<int>(xs.size())) {
      s.learned = true;
      break;
    }
    if (es.stop() != policy::StopReason::None) {
      s.stop = es.stop();
      break;
    }
  }
  for (int r = 0; r < o.evaluation_runs; ++r)
    s.evaluation.push_back(
        run_cap_policy_episode(s.scene, eo, s.policy, episode_seed(o.episode_limit + r)));
  return s;
}

namespace {
json counts_json(const std::vector<CapPolicyEpisode>& runs) {
  json c = {{"perfect", 0}, {"successful", 0}, {"failed", 0},
            {"no_head", 0}, {"slipped", 0},    {"not_firm", 0}};
  for (const auto& e : runs) {
    c[to_string(e.result)] = c[to_string(e.result)].get<int>() + 1;
    if (e.failure != CapFailure::None)
      c[to_string(e.failure)] = c[to_string(e.failure)].get<int>() + 1;
  }
  return c;
}
json scene_json(const CapScene& s) {
  const head::Ellipsoid& e = s.estimate;
  return {{"head", s.head},
          {"estimate", s.fitted ? "fit" : "truth"},
          {"fit_status", head::to_string(s.fit_status)},
          {"fit_reason", s.fit_reason},
          {"fit_rmsd_mm", s.fit_rmsd_mm},
          {"center", {e.center.x(), e.center.y(), e.center.z()}},
          {"radii", {e.a, e.b, e.c}},
          {"v", {e.v().x(), e.v().y(), e.v().z()}},
          {"w", {e.w().x(), e.w().y(), e.w().z()}}};
}
}  // namespace

std::string to_json(const CapSession& s) {
  json gens = json::array();
  for (const auto& g : s.generations) {
    json eps = json::array();
    for (std::size_t i = 0; i < g.episodes.size(); ++i) {
      json e = json::parse(to_json(g.episodes[i]));
      e["control"] = g.control[i];
      eps.push_back(e);
    }
    gens.push_back({{"mean", g.mean}, {"episodes", eps}});
  }
  json ev = json::array();
  for (const auto& e : s.evaluation) ev.push_back(json::parse(to_json(e)));
  return json{{"learned", s.learned},
              {"episodes", s.episodes},
              {"stop", policy::to_string(s.stop)},
              {"head", scene_json(s.scene)},
              {"policy", s.policy},
              {"generations", gens},
              {"evaluation", ev},
              {"counts", counts_json(s.evaluation)}}
      .dump();
}

std::string to_json(const CapLearningOptions& o) {
  const auto& h = o.head;
  const auto& e = o.episode;
  const auto& l = o.learner;
  return json{
      {"head",
       {{"head", h.head},
        {"ellipsoid_radii", {h.ellipsoid_radii.x(), h.ellipsoid_radii.y(), h.ellipsoid_radii.z()}},
        {"ellipsoid_center_z", h.ellipsoid_center_z},
        {"x_m", h.x_m},
        {"y_m", h.y_m},
        {"yaw_deg", h.yaw_deg},
        {"fit", json::parse(to_json(h.fit))}}},
      {"episode",
       {{"spacing", e.spacing},
        {"grip_force", e.grip_force},
        {"finger_friction", e.finger_friction},
        {"grasp_reach", e.grasp_reach},
        {"cap_friction", e.cap_friction},
        {"delta", e.delta},
        {"min_hand_distance", e.min_hand_distance},
        {"path_samples", e.path_samples},
        {"hand_speed", e.hand_speed},
        {"hang_time", e.hang_time},
        {"settle_time", e.settle_time},
        {"tilt_time", e.tilt_time},
        {"tilt", e.tilt},
        {"min_rim_depth", e.min_rim_depth},
        {"crown_gap", e.crown_gap},
        {"fold_rows", e.fold_rows},
        {"max_fold_share", e.max_fold_share},
        {"contact_distance", e.contact_distance},
        {"placement_jitter", e.placement_jitter},
        {"r_successful", e.r_successful},
        {"r_perfect", e.r_perfect},
        {"contact_term", to_string(e.contact_term)},
        {"substeps", e.substeps}}},
      {"learner",
       {{"control_points", l.control_points},
        {"c_contact", l.c_contact},
        {"sigma0", l.sigma0},
        {"phi_init", l.phi_init},
        {"surrogate_preselect", l.surrogate.preselect},
        {"surrogate_k", l.surrogate.k},
        {"surrogate_key", policy::StudyVariant{"", "", l}.key()}}},
      {"population", o.population},
      {"episode_limit", o.episode_limit},
      {"evaluation_runs", o.evaluation_runs}}
      .dump();
}

StudyRun run_cap_learning_study(const CapLearningOptions& options, int sessions,
                                std::uint64_t first_seed, const StudyOptions& run) {
  options.validate();
  require(sessions >= 1, "run_cap_learning_study: sessions = ", sessions, " must be >= 1");
  Study study;
  study.name = "cap learning";
  study.settings = to_json(options);
  for (int i = 0; i < sessions; ++i) study.seeds.push_back(first_seed + i);
  study.run = [options](int, std::uint64_t seed) {
    return to_json(run_cap_learning_session(options, seed));
  };
  return run_study(study, run);
}

}  // namespace hemline::task
