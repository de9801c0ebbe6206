// The interactive detection and grasping experiment of thesis 4.3.4 (Table 4.3) in the simulated
// workcell: a garment is dropped onto the table, the robot picks it up with the initial grasp
// (4.3.1) and turns it to the camera (post-grasp pose), the held-up opening is detected in
// several Kinect frames (4.3.2), and the other hand grasps around its boundary (4.3.3); then
// the first hand lets go. Every stage is scored against the simulator's ground truth.
//
// One trial, stage by stage (a failed stage ends the trial, as in the thesis):
//   initial grasp   the garment segment (cloud points above the table, within its bounds, not
//                   inside the robot's padded link primitives) → initial_grasp() → pre-grasp,
//                   grasp, lift to
//                   the post-grasp pose (the opening's side turned to face the camera, turned
//                   `face_turn_deg` further towards the free hand), post-grasp posture.
//                   Success: the hand holds the garment and no particle touches the table.
//   detection       looks of `detect_frames` frames 1/15 s apart, detect_held() on the
//                   motion-aware mean depth of the last `average_frames` frames in a box around
//                   the hand's image, the expected length = the target opening's rest length;
//                   a look's answer is the frame `consensus_frames` agree with, else its latest
//                   frame with a detection. While a look found none and `detect_retries` last,
//                   the holding hand shakes the garment (`retry_shake_m`), turns it about the
//                   vertical (`retry_turn_deg`) and the robot looks again.
//                   Success: the answer's cycle is the rim: the mean distance of its 1 cm
//                   points to the true rim loop and that of the rim's particles to the cycle
//                   (coverage: not just a piece of it) are both within `rim_tolerance_m`.
//   boundary grasp  a BoundaryGraspPlanner fed every frame's detection → the other hand moves
//                   `boundary_standoff_m` in front of the segment (along −a), to the pre-grasp
//                   (segment middle) and 7 cm along
//                   the approach, closes. Success: it holds particles within `rim_reach_m`
//                   (on the rest shape) of the opening, and still holds the garment
//                   `release_s` after the first hand opened (the grasp did not slip).
// The sim grasp is a pinch at the tool point (every particle within the scene's grasp reach), so
// "thumb inside, fingers outside" is approximated by "pinched next to the rim".
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "hemline/detect/grasp.hpp"
#include "hemline/detect/held.hpp"
#include "hemline/sim/kinect.hpp"
#include "hemline/sim/scene.hpp"

namespace hemline::task {

struct HeldTrialSettings {
  sim::GarmentKind kind = sim::GarmentKind::KnitCap;
  sim::GarmentDims dims;   ///< overrides of the kind's defaults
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
  /// grasp_reach_m (false: every particle in reach; the knit cap then hangs with its opening
  /// pinched: 18/50 instead of 22/50 overall under the last-frame rule).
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
  detect::HeldOptions held;      ///< expected_length_m 0 = the opening's rest length
  int roi_half_px = 140;         ///< detection box: the hand's pixel ± this
  double depth_window_m = 0.35;  ///< … and depth up to the hand's + this (0 = no limit)
  int detect_frames = 4;         ///< frames the detector and the boundary grasp planner see
  int average_frames = 4;  ///< each detection runs on the motion-aware mean of this many frames
  /// Looks after the first when a look's frames found no opening: the holding hand turns the
  /// garment about the vertical (by +retry_turn_deg, −retry_turn_deg, +2·…, …) and the robot
  /// looks again (a re-presentation; 0 = one look, the thesis's protocol; held_trial_settings()
  /// sets 4).
  int detect_retries = 0;
  double retry_turn_deg = 45;
  /// Before each re-presentation's turn the holding hand lifts the garment this far in
  /// retry_shake_s and comes back down as fast (0 = no shake; held_trial_settings() sets 0.1): the
  /// cloth falls again and hangs anew.
  double retry_shake_m = 0;
  double retry_shake_s = 0.25;
  /// Frames agree when the larger of the two mean distances between their 1 cm points (each
  /// set's to the other's closed loop) is at most look_agreement_m. A look's answer is its ok
  /// frame with the most agreeing frames (detect::frame_consensus; ties: the latest) when at
  /// least consensus_frames agree with it, itself included (3 of the 4 frames: the latest frame
  /// is outvoted only by a majority), else its latest ok frame (more than detect_frames = always
  /// the latest, 1 = always the consensus). The look is taken when look_min_frames agree with its
  /// answer, else the robot looks again while retries last (the last look is taken whatever it
  /// found; 1 = the first look with any detection).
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
};

/// The settings for a garment kind: the knit cap is a long beanie (height 0.30 m: elongated, as
/// the initial grasp assumes), v₁ to the wider end; the stocking's open top is its narrower end
/// (the foot is wider); a leg warmer's two ends are alike (either counts); the sweater is the
/// T-shirt-like garment at a child's size (chest 0.60 m, 10 cm sleeves), held higher. Every kind:
/// up to 4 more looks from a turned hold while none found an opening (detect_retries = 4; 0 is
/// the thesis's one look), the garment shaken before each (retry_shake_m 0.1). The knit cap:
/// cycles within ±25 % of the opening's rest length (the detector's default is ±50 %), only
/// cycles whose points face the camera (min_facing 0.2), the 3-D output's depths chosen along the
/// cycle within 2 … 4 px (depth_radius 4); the other kinds: ±50 %, the thesis's selection and
/// p*.
HeldTrialSettings held_trial_settings(sim::GarmentKind kind);

/// The scene of trial `seed`: default workcell without objects or candy, the garment dropped at
/// a random position (± position_jitter) and yaw.
sim::SceneDescription held_trial_scene(const HeldTrialSettings& s);

struct HeldTrial {
  std::uint64_t seed = 0;
  // initial grasp
  bool initial_ok = false;
  std::string
      initial_failure;  ///< no_grasp_point, unreachable, nothing_in_reach, dropped, on_table
  bool v1_towards_opening = false;  ///< the width rule pointed v₁ to the target opening
  detect::InitialGrasp initial;
  // detection
  bool detected = false;
  /// occluded (< half the rim seen), no_cycle, no_match, false_positive; prefixed collapsed_
  /// when the true rim hung as a slit (rim_openness < collapsed_openness), else edge_on_ when the
  /// camera saw its plane nearly edge-on (rim_facing < edge_on_facing)
  std::string detection_failure;
  int frames_ok = 0;  ///< frames of the trial's look with a detection (status ok)
  int looks = 1;      ///< looks taken (1 + the re-presentations)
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
  std::string boundary_failure;  ///< no_segment, unreachable, missed, far_from_rim, dropped
  detect::BoundaryGrasp boundary;
  double grasp_rim_distance_m = -1;  ///< rest-shape distance of the pinched particles to the rim
  double grasp_nearest_m =
      -1;  ///< nearest particle to the pinch (its fingers' span) when it closed
  bool success = false;
  double sim_s = 0;
  std::vector<std::string> events;
  /// The frame of the initial grasp, the detection frame (detection_frame) and its detection
  /// (kept when requested).
  std::optional<sim::KinectCapture> initial_capture;
  std::optional<sim::KinectCapture> capture;
  std::optional<detect::HeldDetection> detection;
  std::vector<Eigen::Vector3d> truth_rim;  ///< at the detection frame
};

/// Runs one trial (deterministic in the seed). `keep_frame`: fill capture/detection/truth_rim.
/// @throws InvalidArgument for invalid settings.
HeldTrial run_held_trial(const HeldTrialSettings& settings, std::uint64_t seed,
                         bool keep_frame = false);

/// The trial as a JSON object (without the frame).
std::string to_json(const HeldTrial& t);
/// Every setting, by name (`hemline task held` writes it next to the trials and resumes only a
/// run made with the same settings).
std::string to_json(const HeldTrialSettings& s);

}  // namespace hemline::task
