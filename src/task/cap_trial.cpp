#include "hemline/task/cap_trial.hpp"

#include <cmath>
#include <numbers>
#include <random>

#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/sim/cloth.hpp"
#include "hemline/sim/garment.hpp"

namespace hemline::task {

using namespace hemline::sim;
using nlohmann::json;

namespace {
// The random batch's ranges (random_cap_settings).
constexpr double kGripRange[2] = {0.2, 6.0};       // N
constexpr double kFrictionRange[2] = {0.05, 1.0};  // μ_s
constexpr double kDepthRange[2] = {0.02, 0.11};    // m
}  // namespace

const char* to_string(CapOutcome o) {
  switch (o) {
    case CapOutcome::Success:
      return "success";
    case CapOutcome::EarlyFailure:
      return "early_failure";
    case CapOutcome::FailureAtRelease:
      return "failure_at_release";
  }
  return "?";
}

CapEpisode run_cap_on_head(const CapTaskSettings& s) {
  require(s.head_radii.allFinite() && (s.head_radii.array() > 0).all(),
          "run_cap_on_head: head radii must be > 0");
  for (const double t :
       {s.open_time, s.pull_time, s.settle_time, s.tilt_time, s.spacing, s.grip_force, s.lift})
    require(std::isfinite(t) && t > 0,
            "run_cap_on_head: times, spacing, grip_force and lift "
            "must be > 0 (got ",
            t, ")");
  require(std::isfinite(s.friction) && s.friction >= 0, "run_cap_on_head: friction = ", s.friction,
          " must be >= 0");
  require(std::isfinite(s.pull_depth) && std::isfinite(s.margin) && s.margin >= 0,
          "run_cap_on_head: pull_depth and margin must be finite, margin >= 0");
  GarmentOptions go;
  go.spacing = s.spacing;
  const Garment cap = make_garment(GarmentKind::KnitCap, go);
  const double crown = s.head_radii.z();
  const double width = cap.mesh.bounds().sizes().x();
  // Upright: pattern x → lateral (centred), pattern y → up (rim at crown + lift), puff → v.
  TriangleMesh mesh = cap.mesh;
  const double x0 = cap.mesh.bounds().min().x();
  for (auto& v : mesh.vertices)
    v = Eigen::Vector3d(v.x() - x0 - width / 2, v.z(), v.y() + crown + s.lift);
  ClothMaterial mat = knit_material();
  mat.friction_static = s.friction;
  mat.friction_kinetic = 0.8 * s.friction;
  ClothOptions co;
  co.substeps = s.substeps;
  co.self_collision_distance = self_collision_distance_for(cap.mesh);
  Cloth cloth(mesh, mat, co);
  EllipsoidShape head;
  head.radii = s.head_radii;
  cloth.add_collider(head);
  // The head stands on a table (its lowest point on it): a cap that slides off lies there.
  cloth.add_collider(PlaneShape{Eigen::Vector3d::UnitZ(), -s.head_radii.z()});

  // The four rim points: lateral corners, middles of the front (+v) and back (−v) chains.
  const auto& rim = cap.openings.front().loop;
  const auto& x = cloth.positions();
  int pick[4] = {rim[0], rim[0], -1, -1};
  double front = 1e9, back = 1e9;
  for (const int v : rim) {
    if (x[v].x() < x[pick[0]].x()) pick[0] = v;
    if (x[v].x() > x[pick[1]].x()) pick[1] = v;
    if (x[v].y() > 0 && std::abs(x[v].x()) < front) front = std::abs(x[v].x()), pick[2] = v;
    if (x[v].y() < 0 && std::abs(x[v].x()) < back) back = std::abs(x[v].x()), pick[3] = v;
  }
  require(pick[2] >= 0 && pick[3] >= 0, "run_cap_on_head: internal error: rim without panels");
  const double angle[4] = {std::numbers::pi, 0, std::numbers::pi / 2, -std::numbers::pi / 2};
  auto at = [](const Eigen::Vector3d& p) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.translation() = p;
    return T;
  };
  int grasp[4];
  Eigen::Vector3d start[4], open[4];
  for (int q = 0; q < 4; ++q) {
    start[q] = x[pick[q]];
    grasp[q] = cloth.grasp(at(start[q]), 0.4 * s.spacing, s.grip_force);  // one panel only
    open[q] = Eigen::Vector3d(std::cos(angle[q]) * (s.head_radii.x() + s.margin),
                              std::sin(angle[q]) * (s.head_radii.y() + s.margin), crown + s.lift);
  }
  constexpr double dt = 1.0 / 240;
  CapEpisode ep;
  const int open_steps = static_cast<int>(std::lround(s.open_time / dt));
  const int pull_steps = static_cast<int>(std::lround(s.pull_time / dt));
  for (int k = 0; k < open_steps + pull_steps; ++k) {
    const double u = std::min(1.0, (k + 1.0) / open_steps);
    const double d = k < open_steps ? 0.0 : (k + 1.0 - open_steps) / pull_steps;
    for (int q = 0; q < 4; ++q) {
      const Eigen::Vector3d p =
          start[q] + u * (open[q] - start[q]) - Eigen::Vector3d(0, 0, d * (s.lift + s.pull_depth));
      cloth.move_grasp(grasp[q], at(p));
    }
    const StepReport r = cloth.step(dt);
    require(r.finite, "run_cap_on_head: the simulation became non-finite");
    ep.max_strain = std::max(ep.max_strain, r.max_strain);
    bool slipped = false;
    for (const int g : grasp) {
      const GraspStatus st = cloth.grasp_status(g);
      ep.max_grasp_force = std::max(ep.max_grasp_force, st.force);
      slipped = slipped || st.slipped;
    }
    if (slipped) {
      ep.outcome = CapOutcome::EarlyFailure;
      ep.slip_time = (k + 1) * dt;
      return ep;
    }
  }
  for (const int g : grasp) cloth.release(g);
  const int settle = static_cast<int>(std::lround(s.settle_time / dt));
  for (int k = 0; k < settle; ++k) cloth.step(dt);
  // Firmness test: tilt gravity towards the face (about the lateral axis).
  cloth.set_gravity(9.81 * Eigen::Vector3d(0, std::sin(s.tilt), -std::cos(s.tilt)));
  const int tilt = static_cast<int>(std::lround(s.tilt_time / dt));
  for (int k = 0; k < tilt; ++k) cloth.step(dt);
  double rim_z = 0;
  for (const int v : rim) rim_z += cloth.positions()[v].z();
  rim_z /= static_cast<double>(rim.size());
  ep.rim_depth = crown - rim_z;
  ep.crown_gap = 1e9;
  for (const auto& p : cloth.positions())
    ep.crown_gap = std::min(ep.crown_gap, (p - Eigen::Vector3d(0, 0, crown)).norm());
  const bool firm = ep.rim_depth >= s.min_rim_depth && ep.crown_gap <= s.crown_gap;
  ep.outcome = firm ? CapOutcome::Success : CapOutcome::FailureAtRelease;
  return ep;
}

CapTaskSettings random_cap_settings(std::uint64_t seed, int k) {
  std::mt19937_64 rng(seed * 0x9e3779b97f4a7c15ULL + static_cast<std::uint64_t>(k));
  std::uniform_real_distribution<double> U(0, 1);
  CapTaskSettings s;
  s.grip_force = kGripRange[0] + (kGripRange[1] - kGripRange[0]) * U(rng);
  s.friction = kFrictionRange[0] + (kFrictionRange[1] - kFrictionRange[0]) * U(rng);
  s.pull_depth = kDepthRange[0] + (kDepthRange[1] - kDepthRange[0]) * U(rng);
  s.open_time = 0.6;
  s.pull_time = 2.4;
  s.settle_time = 2.0;
  s.tilt_time = 2.0;
  return s;
}

std::string cap_batch_settings_json(std::uint64_t seed) {
  const CapTaskSettings s = random_cap_settings(seed, 0);
  return json{{"seed", seed},
              {"grip_n", {kGripRange[0], kGripRange[1]}},
              {"friction", {kFrictionRange[0], kFrictionRange[1]}},
              {"pull_depth_m", {kDepthRange[0], kDepthRange[1]}},
              {"open_time", s.open_time},
              {"pull_time", s.pull_time},
              {"settle_time", s.settle_time},
              {"tilt_time", s.tilt_time},
              {"fixed", json::parse(to_json(CapTaskSettings{}))}}
      .dump();
}

std::string to_json(const CapTaskSettings& s) {
  return json{{"head_radii", {s.head_radii.x(), s.head_radii.y(), s.head_radii.z()}},
              {"spacing", s.spacing},
              {"grip_force", s.grip_force},
              {"friction", s.friction},
              {"pull_depth", s.pull_depth},
              {"margin", s.margin},
              {"lift", s.lift},
              {"open_time", s.open_time},
              {"pull_time", s.pull_time},
              {"settle_time", s.settle_time},
              {"tilt_time", s.tilt_time},
              {"tilt", s.tilt},
              {"min_rim_depth", s.min_rim_depth},
              {"crown_gap", s.crown_gap},
              {"substeps", s.substeps}}
      .dump();
}

std::string to_json(const CapEpisode& e) {
  return json{{"outcome", to_string(e.outcome)},
              {"slip_time_s", e.slip_time},
              {"rim_depth_m", e.rim_depth},
              {"crown_gap_m", e.crown_gap},
              {"max_grasp_force_n", e.max_grasp_force},
              {"max_strain", e.max_strain}}
      .dump();
}

StudyRun run_cap_study(std::uint64_t seed, int episodes, const StudyOptions& options) {
  require(episodes > 0, "run_cap_study: episodes = ", episodes, " must be > 0");
  Study study;
  study.name = "cap";
  study.settings = cap_batch_settings_json(seed);
  study.seeds.assign(static_cast<std::size_t>(episodes), seed);
  study.run = [](int k, std::uint64_t batch_seed) {
    const CapTaskSettings s = random_cap_settings(batch_seed, k);
    json r = json::parse(to_json(run_cap_on_head(s)));
    r["episode"] = k;
    r["grip_n"] = s.grip_force;
    r["friction"] = s.friction;
    r["pull_depth_m"] = s.pull_depth;
    return r.dump();
  };
  return run_study(study, options);
}

CapSummary summarize_cap(const StudyRun& run) {
  CapSummary c;
  c.episodes = static_cast<int>(run.trials.size());
  for (const TrialRecord& r : run.trials) {
    if (!r.ok()) {
      ++c.errors;
      continue;
    }
    const json j = json::parse(r.result);
    require(j.contains("outcome") && j["outcome"].is_string(), "cap episode ", r.index,
            ": a record without an outcome");
    ++c.outcomes[j["outcome"].get<std::string>()];
  }
  return c;
}

std::string cap_episodes_csv(std::uint64_t seed, const StudyRun& run) {
  std::ostringstream out;
  out << "episode,seed,grip_n,friction,pull_depth_m,outcome,slip_time_s,rim_depth_m,crown_gap_m,"
         "max_grasp_force_n,max_strain\n";
  for (const TrialRecord& r : run.trials) {
    if (!r.ok()) continue;
    const json j = json::parse(r.result);
    out << r.index << "," << seed << "," << j["grip_n"].get<double>() << ","
        << j["friction"].get<double>() << "," << j["pull_depth_m"].get<double>() << ","
        << j["outcome"].get<std::string>() << "," << j["slip_time_s"].get<double>() << ","
        << j["rim_depth_m"].get<double>() << "," << j["crown_gap_m"].get<double>() << ","
        << j["max_grasp_force_n"].get<double>() << "," << j["max_strain"].get<double>() << "\n";
  }
  return out.str();
}

}  // namespace hemline::task
