// Learning to put a knit cap on a head in the workcell (thesis 6.3.3, Figures 6.9–6.12): the head
// is fitted on the virtual Kinect's view (head::fit_head), a head-centric B-spline policy
// (head::head_policy_path, N control points φ(θ), Δ = 1 cm) moves both hands from the back pole
// to the front pole, and surrogate-assisted Active-CMA-ES (policy::SurrogateCmaes, λ = 9) learns
// the control points from the episodes' objective (eqs. 6.8–6.9).
//
// The episode (every number a CapEpisodeOptions field):
//   start    the cap (sim::make_garment knit_cap) hangs crown down behind the head, its rim at the
//            hands' height, its near panel towards the head; each hand holds the far panel's rim
//            at its start pose Q(θ = 0) — the thumb inside the cap, between the panels (Fig 6.9a)
//            — with a finite holding force (grip × finger friction: the cap slips out when the
//            cloth pulls harder). The cap hangs still for `hang_time`.
//   path     both hands follow the policy's frames at `hand_speed` (the faster hand sets the
//            pace), the grasped fabric moving rigidly with the hand frame [o p n].
//   release  at θ = π the hands open; the cap settles for `settle_time`; the firmness test tilts
//            gravity by `tilt` towards the face for `tilt_time`.
// Outcomes, judged geometrically against the simulated head (its truth, not the fit):
//   failed      early: a grasp slipped (the thesis's failure (i): too much contact — θ_fail is
//               the θ of the path then) or at release: not firm (failure (ii): too little
//               contact — θ_fail = π);
//   successful  firm: after the test the rim's centroid lies ≥ `min_rim_depth` below the crown
//               (the head's highest point) and a cap particle lies within `crown_gap` of it;
//   perfect     firm and the edge not folded inward: at most `max_fold_share` of the rim
//               particles lie higher than the particle `fold_rows` rows up the pattern from them;
//   no_head     the head fit failed (nothing was run).
// Objective (eq. 6.8): −r_success (10 successful, 20 perfect), else eq. 6.9 with the contact term
// either the thesis's φ_mean of the planned path or (default, ContactTerm::Measured) the
// measured contact as an angle: (π/2)(1 − s), s the mean share of cap particles within
// `contact_distance` of the head surface (above the fitted centre minus c) over the path.
// Safety (6.3.3: no hand–head collision, the cap not overstretched, limited finger force) is
// measured and recorded per episode: the hands' smallest clearance from the head surface, the
// largest cloth strain and the largest holding force.
//
// Simplifications (named with every result): the hands are pinch points holding the fabric they
// touch within `grasp_reach` (no finger colliders — the robot does not push the cloth); the
// hands' motion is kinematic (no arm, no reachability check); the experimenter's placing of the
// cap varies from episode to episode by a lateral shift of up to `placement_jitter` (seeded).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "hemline/head/fit.hpp"
#include "hemline/policy/study.hpp"
#include "hemline/sim/colliders.hpp"
#include "hemline/task/runner.hpp"

namespace hemline::task {

/// How an episode ended (thesis 6.3.3).
enum class CapResult { Perfect, Successful, Failed, NoHead };
/// Why a failed episode failed: the thesis's two failure types.
enum class CapFailure { None, Slipped, NotFirm };
const char* to_string(CapResult r);
const char* to_string(CapFailure f);

/// The contact term of eq. 6.9.
enum class ContactTerm { PhiMean, Measured };
const char* to_string(ContactTerm t);
/// @throws InvalidArgument for another name than "phi_mean" or "measured".
ContactTerm parse_contact_term(const std::string& name);

/// The head the cap is put on and where it stands.
struct CapHeadOptions {
  /// A head model (head_model_names(): a scan from the shared data, seen by the virtual Kinect and
  /// fitted) or "ellipsoid": a built-in ellipsoid head on a neck (no face to fit: its estimate is
  /// its truth, said so in every result).
  std::string head = "lee_perry_smith";
  std::filesystem::path shared_data;                    ///< empty: head_model's rule
  Eigen::Vector3d ellipsoid_radii{0.078, 0.095, 0.11};  ///< "ellipsoid": a, b, c (m)
  double ellipsoid_center_z = 0.3;                      ///< "ellipsoid": centre height (m)
  double x_m = 0, y_m = 0;                              ///< placement on the table (m)
  double yaw_deg = 0;  ///< turned from facing the camera (+x) about world z
  head::HeadFitOptions fit;
  /// @throws InvalidArgument naming the first value out of range.
  void validate() const;
};

/// The scene an episode runs in: the physical head and what the robot knows of it.
struct CapScene {
  std::string head;
  bool fitted = false;  ///< the estimate is a fit (false: the truth, "ellipsoid")
  head::HeadFitStatus fit_status = head::HeadFitStatus::Ok;
  std::string fit_reason;
  head::Ellipsoid estimate;           ///< the head ellipsoid the policy is executed around
  std::vector<sim::Shape> colliders;  ///< the physical head (and table)
  Eigen::Vector3d crown = Eigen::Vector3d::Zero();  ///< the head's highest point (truth)
  Eigen::Vector3d face = Eigen::Vector3d::UnitX();  ///< the true facing direction (horizontal)
  double fit_rmsd_mm = 0;
  bool ok() const { return fit_status == head::HeadFitStatus::Ok; }
};
/// Builds the head, captures it with the virtual Kinect (noise seed `seed`) and fits it.
/// @throws InvalidArgument for invalid options or a head file that cannot be read.
CapScene make_cap_scene(const CapHeadOptions& options, std::uint64_t seed);

struct CapEpisodeOptions {
  double spacing = 0.01;            ///< cap particle spacing (m)
  double grip_force = 6.0;          ///< finger force (N)
  double finger_friction = 0.5;     ///< μ fabric–finger: holding limit = grip × μ
  double grasp_reach = 0.006;       ///< fabric held within this of the pinch point (m)
  double cap_friction = 1.0;        ///< μ_s cap–head (μ_k = 0.8 μ_s)
  double delta = 0.01;              ///< Δ: finger tips from the ellipsoid (m)
  double min_hand_distance = 0.05;  ///< default_frame_limit's (m)
  int path_samples = 91;
  double hand_speed = 0.12;                                    ///< m/s
  double hang_time = 0.5, settle_time = 1.0, tilt_time = 1.0;  ///< s
  double tilt = 0.5;                                           ///< rad
  double min_rim_depth = 0.04, crown_gap = 0.03;               ///< firm (m)
  int fold_rows = 2;
  double max_fold_share = 0.1;
  double contact_distance = 0.006;  ///< m
  double placement_jitter = 0.01;   ///< m
  double c_contact = 0.1;
  double r_successful = 10, r_perfect = 20;
  ContactTerm contact_term = ContactTerm::Measured;
  int substeps = 8;
  /// @throws InvalidArgument naming the first value out of range.
  void validate() const;
};

struct CapPolicyEpisode {
  CapResult result = CapResult::Failed;
  CapFailure failure = CapFailure::None;
  double theta_fail = 0;     ///< rad (π unless it slipped)
  double phi_mean = 0;       ///< of the planned path (rad)
  double contact_share = 0;  ///< mean share of cap particles touching the head along the path
  double value = 0;          ///< f (eq. 6.8)
  double rim_depth = 0, crown_gap = 0, fold_share = 0;  ///< after the firmness test
  double min_hand_clearance = 0;  ///< m, hands to the head surface (< 0: inside)
  double max_strain = 0, max_grasp_force = 0;
  double sim_time = 0;  ///< simulated seconds
  bool firm() const { return result == CapResult::Perfect || result == CapResult::Successful; }
};

/// What an episode's pictures need: the hands' path and the cap at the end.
struct CapEpisodeTrace {
  std::vector<Eigen::Vector3d> left, right;     ///< the hands' pinch points along the path
  std::vector<Eigen::Vector3d> cap_at_release;  ///< the cap's particles when the hands open
  std::vector<Eigen::Vector3d> cap;             ///< the cap's particles after the test
  std::vector<int> rim;                         ///< the rim's particles (indices into cap)
  std::vector<std::array<int, 3>> triangles;
};

/// One episode of the policy `control` (N ≥ 4 control points, each in [0, π/2]: values outside
/// are refused, not clipped — the learner's bounds keep them inside). `seed` draws the cap's
/// placement. A scene whose fit failed gives CapResult::NoHead.
/// @throws InvalidArgument for invalid options or control points, or a head standing so low that
///   the hanging cap would reach the table (the assistive heads without a bust).
CapPolicyEpisode run_cap_policy_episode(const CapScene& scene, const CapEpisodeOptions& options,
                                        std::span<const double> control, std::uint64_t seed,
                                        CapEpisodeTrace* trace = nullptr);
/// {"result", "failure", "theta_fail", "phi_mean", "contact_share", "value", "rim_depth_m",
///  "crown_gap_m", "fold_share", "min_hand_clearance_m", "max_strain", "max_grasp_force_n",
///  "sim_time_s"}.
std::string to_json(const CapPolicyEpisode& e);

/// A learning session (thesis 6.3.3): from φ_init everywhere, SurrogateCmaes (λ = 9, the
/// learner's σ₀, bounds [0, π/2]) until more than half of a generation was successful or perfect
/// (`learned`), the episode budget is spent, or the optimiser stops; then `evaluation_runs` runs
/// of the learned policy (the distribution's mean) with fresh placements.
struct CapLearningOptions {
  CapHeadOptions head;
  CapEpisodeOptions episode;
  /// N, c_contact (copied into the episode's), σ₀, φ_init, the surrogate and the correction
  /// (policy::learner_settings: the thesis's reading by default).
  policy::LearnerSettings learner = policy::learner_settings(policy::StudyReading::Thesis);
  int population = 9;       ///< λ
  int episode_limit = 150;  ///< real episodes per session
  int evaluation_runs = 10;
  /// @throws InvalidArgument naming the first value out of range.
  void validate() const;
};

struct CapGeneration {
  std::vector<std::vector<double>> control;
  std::vector<CapPolicyEpisode> episodes;
  std::vector<double> mean;  ///< the distribution's mean after the generation
};
struct CapSession {
  bool learned = false;
  int episodes = 0;  ///< real learning episodes used
  policy::StopReason stop = policy::StopReason::None;
  CapScene scene;
  std::vector<CapGeneration> generations;
  std::vector<double> policy;  ///< the learned (or last) mean
  std::vector<CapPolicyEpisode> evaluation;
};
/// The seed of real episode k of session `session_seed` (learning episodes 0, 1, …; evaluation
/// run r is episode episode_limit + r).
std::uint64_t cap_episode_seed(std::uint64_t session_seed, int k);
/// One session with seed `seed` (the Kinect's noise, the optimiser and the placements).
/// `on_generation` (optional) is called after each generation.
CapSession run_cap_learning_session(
    const CapLearningOptions& options, std::uint64_t seed,
    const std::function<void(const CapGeneration&)>& on_generation = {});
/// The session as JSON: {learned, episodes, stop, head: {...fit}, policy, generations: [{mean,
/// episodes: [{control, ...episode}]}], evaluation: [episodes], counts: {perfect, successful,
/// failed, no_head}}.
std::string to_json(const CapSession& s);

/// The options by name (the settings record of `hemline policy learn-cap`).
std::string to_json(const CapLearningOptions& o);

/// Sessions seeds first_seed … first_seed + sessions − 1 through the study runner ("cap
/// learning").
StudyRun run_cap_learning_study(const CapLearningOptions& options, int sessions,
                                std::uint64_t first_seed, const StudyOptions& run);

}  // namespace hemline::task
