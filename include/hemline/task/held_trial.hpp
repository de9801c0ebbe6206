// The interactive detection and grasping experiment of thesis 4.3.4 (Table 4.3): a garment lies
// on the table, the robot picks it up with the initial grasp (4.3.1) and turns it to the camera
// (post-grasp pose), the held-up opening is detected over several depth frames (4.3.2, the look
// of detect/look.hpp), and the other hand grasps around its boundary (4.3.3); then the first hand
// lets go.
//
// The trial drives only robot::Robot and robot::DepthSensor (run_held_trial_on): it runs as it is
// on a real robot. In the workcell (run_held_trial) the simulator's ground truth scores each stage
// (HeldTrialScorer); perception never reads it.
//
// One trial, stage by stage (a failed stage ends the trial, as in the thesis):
//   initial grasp   the garment segment (cloud points `table_cut_m` above the table, within its
//                   bounds, not on the robot: the self-filter with a 2 cm padding) →
//                   initial_grasp() → pre-grasp, grasp, lift to the post-grasp pose (the opening's
//                   side turned to face the camera, turned `face_turn_deg` further towards the
//                   free hand), post-grasp posture. Fails when the hand cannot reach or close on
//                   cloth, or drops it; scored: no particle touches the table (on_table).
//   detection       looks of `detect_frames` frames 1/15 s apart, each detection on the
//                   motion-aware mean depth of `average_frames` frames in a box around the
//                   hand's image (`roi_half_px` to the sides and below, a third of it above) and
//                   up to `depth_window_m` behind the hand, the robot's pixels masked (the
//                   self-filter with a 1.5 cm padding, grown by 2 px); the expected length is the
//                   target opening's rest length (the garment model's) unless held.expected_
//                   length_m is given. A look's answer is the frame `consensus_frames` agree with,
//                   else its latest frame with a detection. While a look found none (or fewer
//                   than `look_min_frames` agree) and `detect_retries` last, the holding hand
//                   shakes the garment (`retry_shake_m`), turns it about the vertical
//                   (`retry_turn_deg`) and the robot looks again. Scored: the answer's cycle is
//                   the rim — the mean distance of its 1 cm points to the true rim loop and that
//                   of the rim's particles to the cycle (coverage: not just a piece of it) are
//                   both within `rim_tolerance_m`.
//   boundary grasp  the look's boundary grasp (its agreeing frames through the BoundaryGrasp-
//                   Planner) → the other hand moves `boundary_standoff_m` in front of the segment
//                   (along −a), to the pre-grasp (segment middle) and 7 cm along the approach,
//                   closes; then the first hand opens. Fails when the hand cannot reach the
//                   poses, closes on nothing, or drops the garment within `release_s`; scored:
//                   the pinched particles lie within `rim_reach_m` (rest shape) of the rim.
// The simulated grasp is a pinch at the tool point (every particle within the scene's grasp
// reach), so "thumb inside, fingers outside" is approximated by "pinched next to the rim".
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hemline/core/frame.hpp"
#include "hemline/detect/grasp.hpp"
#include "hemline/detect/held.hpp"
#include "hemline/robot/robot.hpp"
#include "hemline/robot/sensor.hpp"
#include "hemline/sim/scene.hpp"

namespace hemline::task {

/// Every setting of the trial. The defaults are the knit cap's trial (the thesis's garment);
/// held_trial_settings(kind) changes what differs for another kind.
struct HeldTrialSettings {
  sim::GarmentKind kind = sim::GarmentKind::KnitCap;
  /// Overrides of the kind's pattern dimensions: the knit cap is a long beanie (height 0.30 m:
  /// elongated, as the initial grasp assumes).
  sim::GarmentDims dims{{"height", 0.30}};
  double spacing = 0.015;  ///< particle spacing (m)
  /// The opening to detect; empty = the one v₁ points to (the nearest to the far end of v₁).
  std::string opening;
  double drop_height = 0.3;               ///< m above the table (thesis: ~50 cm by hand)
  double position_jitter = 0.06;          ///< drop position ± (m) around drop_center
  Eigen::Vector2d drop_center{0.0, 0.0};  ///< on the table
  double settle_s = 1.5;                  ///< after the drop
  double table_cut_m = 0.012;             ///< garment points: this far above the table
  /// The simulated hands' grasp reach: cloth within this of the pinch point is caught. 3 cm
  /// (the workcell's default is 1.5 cm): in the pre-grasp posture thumb and forefinger are
  /// ~6 cm apart, so closing them catches fabric within ~3 cm of the point they meet at.
  double grasp_reach_m = 0.03;
  /// The hands take only the cloth layer their pinch touches (a garment lying flat: its top
  /// layer, as the thesis's thumb and forefinger closing from above do), not both layers within
  /// grasp_reach_m (false: every particle in reach).
  bool grasp_touched_layer = true;
  /// The simulated fingers' span: a closing hand takes cloth within grasp_reach_m of the segment
  /// from its tool point (the fingertips) this far back towards the palm. 7 cm = d_grasp: the
  /// boundary grasp puts the fingertips 7 cm past the rim so that thumb (inside) and forefinger
  /// (outside) straddle the wall from the rim to their tips; 0 = the tool point alone, which
  /// misses a wall that curves away from the approach line within those 7 cm.
  double finger_span_m = 0.07;
  /// The robot's collision primitives that push the cloth (the scene's robot.cloth_contact
  /// regex); empty = none.
  std::string cloth_contact;
  /// The Kinect (the workcell's: across the table, facing the robot, 45° down).
  double camera_azimuth_deg = 0, camera_elevation_deg = 45, camera_distance_m = 1.1;
  Eigen::Vector3d camera_target{0.0, 0.0, 0.0};
  detect::InitialGraspOptions initial;
  /// Post-grasp hand position (world) for the left hand; y is mirrored for the right hand (the
  /// garment hangs on the holding hand's side, its opening turned to the free hand). Held back
  /// over the table's rear half: the boundary grasp approaches into the opening, away from the
  /// camera — towards the robot — which the arms reach only for x ≲ 0.05 m.
  Eigen::Vector3d hold_position{-0.12, 0.06, 0.32};
  double face_turn_deg = 30;  ///< the opening faces the camera turned this far to the free hand
  double hold_settle_s = 1.5;
  /// The detector: normals over ±3 px and a cosine threshold of 0.8 for a garment 1.3–1.5 m from
  /// the Kinect; the knit cap's cycles within ±25 % of the opening's rest length (the detector's
  /// default is ±50 %), only cycles facing the camera (min_facing 0.2), the 3-D output's depths
  /// chosen along the cycle within 2 … 4 px (depth_radius 4). expected_length_m 0 = the target
  /// opening's rest length.
  detect::HeldOptions held = held_trial_detector();
  int roi_half_px = 140;         ///< detection box: the hand's pixel ± this (a third above)
  double depth_window_m = 0.35;  ///< … and depth up to the hand's + this (0 = no limit)
  int detect_frames = 4;         ///< frames the detector and the boundary grasp planner see
  int average_frames = 4;  ///< each detection runs on the motion-aware mean of this many frames
  /// Looks after the first when a look's frames found no opening: the holding hand turns the
  /// garment about the vertical (by +retry_turn_deg, −retry_turn_deg, +2·…, …) and the robot
  /// looks again (a re-presentation; 0 = one look, the thesis's protocol).
  int detect_retries = 4;
  double retry_turn_deg = 45;
  /// Before each re-presentation's turn the holding hand lifts the garment this far in
  /// retry_shake_s and comes back down as fast (0 = no shake): the cloth falls again and hangs
  /// anew.
  double retry_shake_m = 0.1;
  double retry_shake_s = 0.25;
  /// Frames agree when the larger of the two mean distances between their 1 cm points (each
  /// set's to the other's closed loop) is at most look_agreement_m. A look's answer is its ok
  /// frame with the most agreeing frames (detect::look) when at least consensus_frames agree with
  /// it, itself included (3 of the 4 frames: the latest frame is outvoted only by a majority),
  /// else its latest ok frame. The look is taken when look_min_frames agree with its answer,
  /// else the robot looks again while retries last (the last look is taken whatever it found;
  /// 1 = the first look with any detection).
  double look_agreement_m = 0.02;
  int consensus_frames = 3;
  int look_min_frames = 1;
  detect::BoundaryGraspOptions boundary;
  double boundary_standoff_m = 0.03;  ///< the other hand comes to the pre-grasp from this far back
  /// The planner passes over boundary segments whose stand-off, pre-grasp or grasp pose the
  /// other arm cannot reach (IK within the joint limits), taking the lowest-E reachable one;
  /// false: the lowest-E segment, reachable or not (the thesis's rule).
  bool boundary_reach_check = true;
  /// The free hand's move from its home to the stand-off is a free-space (joint-space) move; the
  /// last 3 + 7 cm to the pre-grasp and the grasp stay straight lines. false: a straight line
  /// all the way, which crosses joint limits on the way to poses the arm does reach.
  bool free_approach = true;
  double rim_tolerance_m = 0.03;
  /// A failed detection of a rim hanging this flat (√(λ₂/λ₁) of its 3-D points below this) is
  /// classed "collapsed_…": the opening hung closed, a slit (the thesis's "not visible" case).
  double collapsed_openness = 0.25;
  /// A failed detection of an open rim whose plane the camera sees this nearly edge-on (|cos| of
  /// the angle between the rim's normal and the ray to the camera below this; 0.5 = the plane
  /// within 30° of the ray) is classed "edge_on_…": the opening was not turned to the camera (the
  /// thesis's isolated evaluation held every garment "such that one opening was visible").
  double edge_on_facing = 0.5;
  /// Boundary grasp: pinched particles this close to the rim on the rest shape (the pinch sits
  /// d_grasp = 7 cm past the rim, the rim between thumb and fingers nearer the palm).
  double rim_reach_m = 0.09;
  double release_s = 1.0;
  /// @throws InvalidArgument naming the problem.
  void validate() const;
  /// The detector settings of the trial (held's default).
  static detect::HeldOptions held_trial_detector();
};

/// The settings for a garment kind: HeldTrialSettings{} (the knit cap's) with what differs for
/// the kind. The stocking's open top is its narrower end (the foot is wider), it and the leg
/// warmer are grasped nearer the opening (line_offset 1.4) and held higher (0.6 / 0.45 m), the
/// camera aimed 0.3 m below the hold; the T-shirt-like garment is the sweater at a child's size
/// (chest 0.60 m, 10 cm sleeves), held at 0.45 m. Every kind but the knit cap: the pattern's
/// default dimensions (but the sweater's), cycles within ±50 %, the thesis's selection (no facing
/// test) and p* (depth_radius −1).
HeldTrialSettings held_trial_settings(sim::GarmentKind kind);

/// The scene of a trial: default workcell without objects or candy, the garment dropped at a
/// random position (± position_jitter) and yaw (Workcell::reset with the trial's seed).
sim::SceneDescription held_trial_scene(const HeldTrialSettings& s);

enum class InitialFailure { None, NoGraspPoint, Unreachable, NothingInReach, Dropped, OnTable };
/// "", "no_grasp_point", "unreachable", "nothing_in_reach", "dropped", "on_table".
const char* to_string(InitialFailure f);
/// occluded (< half the rim seen), no_cycle, no_match, false_positive.
enum class DetectionFailure { None, Occluded, NoCycle, NoMatch, FalsePositive };
/// How the true rim hung when a detection failed: open, collapsed (a slit: rim_openness below
/// collapsed_openness) or open but edge-on to the camera (rim_facing below edge_on_facing).
enum class RimView { Open, Collapsed, EdgeOn };
enum class BoundaryFailure { None, NoSegment, Unreachable, Missed, FarFromRim, Dropped };
/// "", "no_segment", "unreachable", "missed", "far_from_rim", "dropped".
const char* to_string(BoundaryFailure f);

struct HeldTrial {
  std::uint64_t seed = 0;
  // initial grasp
  bool initial_ok = false;
  InitialFailure initial_failure = InitialFailure::None;
  bool v1_towards_opening = false;  ///< the width rule pointed v₁ to the target opening
  detect::InitialGrasp initial;
  // detection
  bool detected = false;
  DetectionFailure detection_failure = DetectionFailure::None;
  RimView rim_view = RimView::Open;  ///< with a detection failure other than occluded
  int frames_ok = 0;                 ///< frames of the trial's look with a detection (status ok)
  int looks = 1;                     ///< looks taken (1 + the re-presentations)
  /// Every detection frame of every look, scored against the true rim at that frame.
  struct LookFrame {
    int look = 0, frame = 0;
    bool ok = false;  ///< status ok
    double length_m = 0, convex_ratio = 0;
    double rim_error_m = -1, rim_coverage_m = -1;  ///< as below (−1: no detection)
    /// the detected loop's openness and facing (`detect::loop_shape` of its 1 cm points), as
    /// rim_openness and rim_facing below
    double openness = 0, facing = 0;
    /// detect::loop_disagreement_m with each earlier ok frame of the look, in order
    std::vector<double> agreement_m;
  };
  std::vector<LookFrame> frames;
  /// The frame (0 … detect_frames − 1) of the trial's look whose detection is the trial's: of
  /// those with status ok, the consensus (consensus_frames agree) or the latest, else the last
  int detection_frame = 0;
  int support = 0;         ///< ok frames of the look agreeing with it, itself included (0: none ok)
  double rim_visible = 0;  ///< share of the true rim's particles seen (last frame)
  double rim_openness = 0;  ///< √(λ₂/λ₁) of the true rim's points (1 round, 0 a slit)
  /// |cos| of the angle between the true rim's normal (its points' least principal axis) and the
  /// ray from the rim's centre to the camera: 1 = the opening faces the camera, 0 = edge-on
  double rim_facing = 0;
  double rim_error_m = -1;     ///< mean distance detected points → true rim (detection frame)
  double rim_coverage_m = -1;  ///< mean distance true rim points → detected loop
  /// The detection frame's candidate cycles scored against the true rim (what a different
  /// selection rule would have found): detect::HeldDetection::candidates with the two distances
  /// above computed for each (those of length_ok ones; −1 for the others).
  struct CandidateScore {
    double length_m = 0, convex_ratio = 0, facing = 0;
    bool length_ok = false;
    double rim_error_m = -1, rim_coverage_m = -1;
  };
  std::vector<CandidateScore> candidates;
  int selected_candidate = -1;  ///< index into candidates (detect::HeldDetection::selected)
  double detect_ms = 0;         ///< median detector time per frame
  bool search_complete = true;
  std::string detection_message;  ///< the detection frame's detector message (why no match, …)
  // boundary grasp
  bool boundary_ok = false;
  BoundaryFailure boundary_failure = BoundaryFailure::None;
  detect::BoundaryGrasp boundary;
  double grasp_rim_distance_m = -1;  ///< rest-shape distance of the pinched particles to the rim
  double grasp_nearest_m =
      -1;  ///< nearest particle to the pinch (its fingers' span) when it closed
  bool success = false;
  bool scored = false;  ///< stages scored against a ground truth (a simulated run)
  double sim_s = 0;
  std::vector<std::string> events;
  /// The frame of the initial grasp, the detection frame (detection_frame) and its detection
  /// (kept when requested).
  std::optional<Frame> initial_capture;
  std::optional<Frame> capture;
  std::optional<detect::HeldDetection> detection;
  std::vector<Eigen::Vector3d> truth_rim;  ///< at the detection frame
};

/// "occluded", "no_cycle", … with the rim view's prefix ("collapsed_no_match", "edge_on_…"; none
/// for occluded or an open rim); "" without a failure.
std::string detection_failure_name(const HeldTrial& t);

/// What a trial may know of and do in its surroundings: the robot, the camera, the table (top at
/// z = 0 of the world, |x| ≤ half.x, |y| ≤ half.y).
struct HeldCell {
  robot::Robot& robot;
  robot::DepthSensor& camera;
  Eigen::Vector2d table_half_size;
};

/// The ground truth of a simulated trial: what it scores each stage with (never read by the
/// trial's perception or motions). Implemented over the workcell in held_trial.cpp.
class HeldTrialScorer {
 public:
  virtual ~HeldTrialScorer() = default;
  /// Chooses the target opening after the initial grasp was planned (the one v₁ points to, or
  /// settings.opening) and tells whether v₁ points to it; returns the opening's rest length.
  virtual double choose_opening(const detect::InitialGrasp& g, bool& v1_towards_opening) = 0;
  virtual bool garment_lifted() const = 0;
  /// The target opening's particles now.
  virtual std::vector<Eigen::Vector3d> rim() const = 0;
  /// Share of the rim's particles the camera's last frame saw.
  virtual double rim_visible() const = 0;
  /// The nearest particle to a pinch (the fingers' segment) with the hand at X_world_hand.
  virtual double nearest_particle(const Eigen::Isometry3d& X_world_hand) const = 0;
  /// The least rest-shape distance of the particles `hand` holds to the rim.
  virtual double grasp_rim_distance(robot::Hand hand) const = 0;
  virtual double time() const = 0;
};

/// Runs one trial in the workcell (deterministic in the seed), scored against its truth.
/// `keep_frame`: fill capture/detection/truth_rim.
/// @throws InvalidArgument for invalid settings.
HeldTrial run_held_trial(const HeldTrialSettings& settings, std::uint64_t seed,
                         bool keep_frame = false);

/// Runs one trial on any robot and camera; `scorer` (may be null: a real robot, nothing
/// scored; then held.expected_length_m must be > 0) scores the stages. `seed` seeds a simulated
/// camera's noise.
/// @throws InvalidArgument for invalid settings.
HeldTrial run_held_trial_on(const HeldTrialSettings& settings, HeldCell& cell,
                            HeldTrialScorer* scorer, std::uint64_t seed, bool keep_frame = false);

/// The trial as a JSON object (without the frame).
std::string to_json(const HeldTrial& t);
/// Every setting, by name (`hemline task held` writes it next to the trials and resumes only a
/// run made with the same settings).
std::string to_json(const HeldTrialSettings& s);
/// Sets the settings named in a JSON object (the keys of to_json(HeldTrialSettings), nested
/// objects for the nested settings; keys not given keep their values), then validates.
/// @throws InvalidArgument naming the key for an unknown key, a wrong type or an invalid value.
void apply_json(HeldTrialSettings& s, const std::string& json_object, const std::string& source);

}  // namespace hemline::task
