#include "hemline/task/held_trial.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <set>

#include "hemline/core/error.hpp"
#include "hemline/core/hash.hpp"
#include "hemline/core/polyline.hpp"
#include "hemline/detect/look.hpp"
#include "hemline/filter/self_filter.hpp"
#include "hemline/robot/pattern.hpp"
#include "hemline/sim/cell.hpp"
#include "hemline/sim/workcell.hpp"
#include "json_fields.hpp"

namespace hemline::task {

using robot::Hand;
using robot::HandPosture;

template <class S, class V>
requires std::is_same_v<std::remove_const_t<S>, HeldTrialSettings>
void visit_fields(S& s, V&& v) {
  v("kind", s.kind);
  v("dims", s.dims);
  v("spacing", s.spacing);
  v("opening", s.opening);
  v("drop_height", s.drop_height);
  v("position_jitter", s.position_jitter);
  v("drop_center", s.drop_center);
  v("settle_s", s.settle_s);
  v("table_cut_m", s.table_cut_m);
  v("grasp_reach_m", s.grasp_reach_m);
  v("grasp_touched_layer", s.grasp_touched_layer);
  v("finger_span_m", s.finger_span_m);
  v("cloth_contact", s.cloth_contact);
  v("camera_azimuth_deg", s.camera_azimuth_deg);
  v("camera_elevation_deg", s.camera_elevation_deg);
  v("camera_distance_m", s.camera_distance_m);
  v("camera_target", s.camera_target);
  v("initial", s.initial);
  v("hold_position", s.hold_position);
  v("face_turn_deg", s.face_turn_deg);
  v("hold_settle_s", s.hold_settle_s);
  v("held", s.held);
  v("roi_half_px", s.roi_half_px);
  v("depth_window_m", s.depth_window_m);
  v("detect_frames", s.detect_frames);
  v("average_frames", s.average_frames);
  v("detect_retries", s.detect_retries);
  v("retry_turn_deg", s.retry_turn_deg);
  v("retry_shake_m", s.retry_shake_m);
  v("retry_shake_s", s.retry_shake_s);
  v("look_agreement_m", s.look_agreement_m);
  v("consensus_frames", s.consensus_frames);
  v("look_min_frames", s.look_min_frames);
  v("boundary", s.boundary);
  v("boundary_standoff_m", s.boundary_standoff_m);
  v("boundary_reach_check", s.boundary_reach_check);
  v("free_approach", s.free_approach);
  v("rim_tolerance_m", s.rim_tolerance_m);
  v("collapsed_openness", s.collapsed_openness);
  v("edge_on_facing", s.edge_on_facing);
  v("rim_reach_m", s.rim_reach_m);
  v("release_s", s.release_s);
}

namespace {

constexpr double kPi = 3.14159265358979323846;
/// The Kinect's frames of a look (15 Hz, every second of its 30 Hz frames).
constexpr double kFramePeriodS = 1.0 / 15;
// The trial's motions and the time each takes (s).
constexpr double kOpenHandS = 0.1;          ///< a hand opens to the pre-grasp posture
constexpr double kCloseHandS = 0.3;         ///< a hand closes on the fabric
constexpr double kPreGraspMoveS = 2.0;      ///< initial grasp: home → pre-grasp (5 cm above Q)
constexpr double kGraspMoveS = 0.8;         ///< … pre-grasp → grasp
constexpr double kPostGraspMoveS = 2.5;     ///< … grasp → post-grasp pose (the garment lifted)
constexpr double kTurnS = 1.5;              ///< a re-presentation's turn about the vertical
constexpr double kApproachMoveS = 2.5;      ///< boundary grasp: home → stand-off
constexpr double kBoundaryPreGraspS = 0.8;  ///< … stand-off → pre-grasp
constexpr double kBoundaryGraspS = 1.0;     ///< … pre-grasp → grasp (7 cm along a)
/// A motion is waited for at most its duration plus this.
constexpr double kMotionSlackS = 5.0;
/// Self-filter paddings: the garment segment drops points within 2 cm of the robot; the
/// detector's mask takes points within 1.5 cm, grown by 2 px.
constexpr double kSegmentRobotPaddingM = 0.02;
constexpr double kMaskRobotPaddingM = 0.015;
constexpr int kMaskGrowPx = 2;
/// The garment segment stays this far inside the table's edges.
constexpr double kTableMarginM = 0.02;

/// The trial's robot moves: each waits until the motion ended; false (event recorded) if the
/// robot refused it or it stopped early.
struct Motions {
  robot::Robot& robot;
  HeldTrial& t;
  bool move(Hand h, const Eigen::Isometry3d& X, double duration, const std::string& what,
            bool free = false) {
    const robot::MotionResult r =
        free ? robot.move_hand_free(h, X, duration) : robot.move_hand(h, X, duration);
    if (!r.accepted) {
      t.events.push_back(what + ": refused (" + r.message + ")");
      return false;
    }
    robot.wait_motions(duration + kMotionSlackS);
    const std::string err = robot.motion_error(h);
    if (!err.empty()) {
      t.events.push_back(what + ": stopped (" + err + ")");
      return false;
    }
    return true;
  }
  void posture(Hand h, HandPosture p, double wait) {
    robot.set_posture(h, p);
    robot.wait(wait);
  }
};

/// What the detection stage hands the boundary grasp: the hands and the post-grasp pose.
struct Hold {
  Hand holding = Hand::Left, free = Hand::Right;
  Eigen::Isometry3d post = Eigen::Isometry3d::Identity();
  double expected_length_m = 0;
};

// --- initial grasp (4.3.1) ---
std::optional<Hold> initial_stage(const HeldTrialSettings& s, HeldCell& cell,
                                  HeldTrialScorer* scorer, std::uint64_t seed, bool keep_frame,
                                  HeldTrial& t) {
  Motions m{cell.robot, t};
  auto failed = [&](InitialFailure f) {
    t.initial_failure = f;
    return std::nullopt;
  };
  cell.robot.wait(s.settle_s);
  const Frame frame = cell.camera.capture(splitmix64(seed + 101));
  if (keep_frame) t.initial_capture = frame;
  // The garment segment (thesis 4.1.2): above the table (3σ of the Kinect's noise there),
  // within its bounds, and not the robot (the self-filter).
  std::vector<Eigen::Vector3d> candidates;
  const Eigen::Vector2d half = cell.table_half_size;
  for (const auto& p : frame.cloud.xyz()) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d q = p.cast<double>();
    if (q.z() <= s.table_cut_m || std::abs(q.x()) >= half.x() - kTableMarginM ||
        std::abs(q.y()) >= half.y() - kTableMarginM)
      continue;
    candidates.push_back(q);
  }
  const std::vector<robot::Primitive> links = cell.robot.collision_primitives();
  const std::vector<std::uint8_t> on_robot =
      filter::robot_points(candidates, filter::RobotVolume(links, kSegmentRobotPaddingM));
  std::vector<Eigen::Vector3d> pts;
  for (std::size_t i = 0; i < candidates.size(); ++i)
    if (!on_robot[i]) pts.push_back(candidates[i]);
  if (pts.size() < 10) {
    t.events.push_back("initial: only " + std::to_string(pts.size()) + " garment points");
    return failed(InitialFailure::NoGraspPoint);
  }
  t.initial = detect::initial_grasp(pts, s.initial);
  Hold hold;
  hold.expected_length_m = s.held.expected_length_m;
  if (scorer) {
    const double rest = scorer->choose_opening(t.initial, t.v1_towards_opening);
    if (hold.expected_length_m == 0) hold.expected_length_m = rest;
  }
  if (!t.initial.found) {
    t.events.push_back("initial: " + t.initial.message);
    return failed(InitialFailure::NoGraspPoint);
  }
  hold.holding = t.initial.hand;
  hold.free = robot::other(hold.holding);
  const Hand h1 = hold.holding;
  m.posture(h1, HandPosture::PreGrasp, kOpenHandS);
  if (!m.move(h1, t.initial.pre_grasp, kPreGraspMoveS, "pre-grasp") ||
      !m.move(h1, t.initial.grasp, kGraspMoveS, "grasp"))
    return failed(InitialFailure::Unreachable);
  m.posture(h1, HandPosture::Grasp, kCloseHandS);
  if (!cell.robot.holding(h1)) return failed(InitialFailure::NothingInReach);
  // Post-grasp: the opening's side faces the camera, turned towards the free hand, at the hold
  // position on the holding hand's side (y mirrored for the right hand).
  const Eigen::Vector3d at(s.hold_position.x(),
                           (h1 == Hand::Left ? 1.0 : -1.0) * s.hold_position.y(),
                           s.hold_position.z());
  Eigen::Vector3d face = cell.camera.camera().X_world_camera().translation() - at;
  face.z() = 0;
  const double turn = (hold.free == Hand::Left ? 1.0 : -1.0) * s.face_turn_deg * kPi / 180;
  face = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * face;
  hold.post = detect::post_grasp_pose(t.initial, at, face);
  if (!m.move(h1, hold.post, kPostGraspMoveS, "post-grasp"))
    return failed(InitialFailure::Unreachable);
  m.posture(h1, HandPosture::PostGrasp, s.hold_settle_s);
  if (!cell.robot.holding(h1)) return failed(InitialFailure::Dropped);
  if (scorer && !scorer->garment_lifted()) return failed(InitialFailure::OnTable);
  t.initial_ok = true;
  return hold;
}

/// One look's frames as the camera saw them, the detector's view of each, and (for scoring)
/// the true rim at each detection frame.
struct LookCapture {
  std::vector<detect::LookView> views;
  std::vector<std::vector<Eigen::Vector3d>> rims;  ///< per detection frame (scored runs)
  std::vector<Frame> frames;                       ///< per detection frame (kept when asked)
};

/// The frames of look `look` (the k-th frame overall is captured with noise seed seed + 1000 + k
/// of the trial), each with its region: the box around the holding hand's image and the depth
/// window behind it (the last box stays when the hand does not project), the robot's pixels
/// masked.
LookCapture capture_look(const HeldTrialSettings& s, HeldCell& cell, HeldTrialScorer* scorer,
                         std::uint64_t seed, int look, Hand h1, std::optional<PixelBox>& roi,
                         bool keep_frame) {
  LookCapture lc;
  const Camera& cam = cell.camera.camera();
  const int W = cam.intrinsics().width, H = cam.intrinsics().height;
  const int per_look = s.average_frames - 1 + s.detect_frames;
  for (int i = 0; i < per_look; ++i) {
    cell.robot.wait(kFramePeriodS);
    const std::uint64_t k = static_cast<std::uint64_t>(look * per_look + i);
    Frame frame = cell.camera.capture(splitmix64(seed + 1000 + k));
    detect::LookView& view = lc.views.emplace_back();
    view.depth = frame.depth;
    view.camera = cam;
    if (i < s.average_frames - 1) continue;  // averaged only
    const Eigen::Vector3d hand = cell.robot.hand_pose(h1).translation();
    const Eigen::Vector2d uv = cam.project_world(hand);
    if (s.depth_window_m > 0)
      view.max_depth_m = (cam.X_world_camera().isometry().inverse() * hand).z() + s.depth_window_m;
    if (uv.allFinite()) {
      const PixelBox box{std::clamp(static_cast<int>(uv.x()) - s.roi_half_px, 0, W - 1),
                         std::clamp(static_cast<int>(uv.y()) - s.roi_half_px / 3, 0, H - 1),
                         std::clamp(static_cast<int>(uv.x()) + s.roi_half_px, 1, W),
                         std::clamp(static_cast<int>(uv.y()) + 2 * s.roi_half_px, 1, H)};
      if (!box.empty()) roi = box;
    }
    view.roi = roi;
    // Self-filter (thesis 4.1.2): the robot's pixels are not the garment.
    filter::RobotPixelOptions po;
    po.region = roi;
    po.grow_px = kMaskGrowPx;
    view.exclude = filter::robot_pixels(
        frame.cloud, filter::RobotVolume(cell.robot.collision_primitives(), kMaskRobotPaddingM),
        po);
    if (scorer) lc.rims.push_back(scorer->rim());
    if (keep_frame) lc.frames.push_back(std::move(frame));
  }
  return lc;
}

/// The detection stage's answer: the detection scored as the trial's and the frame it came from.
struct Answer {
  detect::HeldDetection detection;
  std::vector<Eigen::Vector3d> rim;
  std::optional<Frame> frame;
};

// --- detection (4.3.2): looks until one is taken, feeding the boundary grasp planner (4.3.3) ---
Answer detection_stage(const HeldTrialSettings& s, HeldCell& cell, HeldTrialScorer* scorer,
                       std::uint64_t seed, bool keep_frame, const Hold& hold, HeldTrial& t) {
  Motions m{cell.robot, t};
  const Hand h1 = hold.holding, h2 = hold.free;
  detect::HeldOptions ho = s.held;
  ho.expected_length_m = hold.expected_length_m;
  const Eigen::Vector3d cam_pos = cell.camera.camera().X_world_camera().translation();
  const Eigen::Vector3d base = cell.robot.base_pose().translation();
  const Eigen::Vector3d robot_point(base.x(), base.y(), s.hold_position.z());
  detect::BoundaryGraspPlanner planner(h2, robot_point, cam_pos, s.boundary);
  auto reachable = [&](const detect::BoundaryGrasp& g) {
    Eigen::Isometry3d before = g.pre_grasp;
    before.translation() -= s.boundary_standoff_m * g.approach;
    return cell.robot.reachable(h2, before) && cell.robot.reachable(h2, g.pre_grasp) &&
           cell.robot.reachable(h2, g.grasp);
  };
  std::function<bool(const detect::BoundaryGrasp&)> feasible;
  if (s.boundary_reach_check) feasible = reachable;
  const detect::LookOptions lo{s.average_frames, s.look_agreement_m, s.consensus_frames};
  std::vector<double> times;
  std::optional<PixelBox> roi = s.held.roi;
  Answer answer;
  for (int look = 0; look <= s.detect_retries; ++look) {
    if (look > 0) {
      // A re-presentation: shake, then turn the hold about the vertical by ±retry_turn_deg,
      // ±2·… in turn, settle; a turn the arm cannot make skips the look.
      const double angle =
          (look % 2 == 1 ? 1.0 : -1.0) * ((look + 1) / 2) * s.retry_turn_deg * kPi / 180;
      Eigen::Isometry3d turned = hold.post;
      turned.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) * hold.post.linear();
      if (s.retry_shake_m > 0) {
        Eigen::Isometry3d up = cell.robot.hand_pose(h1);
        up.translation().z() += s.retry_shake_m;
        const Eigen::Isometry3d down = cell.robot.hand_pose(h1);
        if (m.move(h1, up, s.retry_shake_s, "shake up"))
          m.move(h1, down, s.retry_shake_s, "shake down");
      }
      if (!m.move(h1, turned, kTurnS, "re-presentation")) continue;
      cell.robot.wait(s.hold_settle_s);
      t.looks = look + 1;
    }
    LookCapture lc = capture_look(s, cell, scorer, seed, look, h1, roi, keep_frame);
    detect::Look L = detect::look(lc.views, ho, lo, &planner, feasible);
    for (std::size_t i = 0; i < L.frames.size(); ++i) {
      const detect::HeldDetection& det = L.frames[i].detection;
      times.push_back(det.total_ms);
      HeldTrial::LookFrame& lf = t.frames.emplace_back();
      lf.look = look;
      lf.frame = static_cast<int>(i);
      lf.ok = det.status == detect::HeldStatus::Ok;
      if (!lf.ok) continue;
      lf.length_m = det.length_m;
      lf.convex_ratio = det.convex_ratio;
      if (scorer) {
        lf.rim_error_m = mean_distance_to_closed_polyline(det.abcm_points, lc.rims[i]);
        lf.rim_coverage_m = mean_distance_to_closed_polyline(lc.rims[i], det.abcm_points);
      }
      const detect::LoopShape sh = detect::loop_shape(det.abcm_points, cam_pos);
      lf.openness = sh.openness;
      lf.facing = sh.facing;
      lf.agreement_m = L.frames[i].agreement_m;
    }
    t.frames_ok = L.found;
    t.support = static_cast<int>(L.agreeing.size());
    if (L.grasp) t.boundary = *L.grasp;
    const std::size_t a = static_cast<std::size_t>(L.answer);
    t.detection_frame = L.answer;
    answer.detection = std::move(L.frames[a].detection);
    answer.rim = scorer ? std::move(lc.rims[a]) : std::vector<Eigen::Vector3d>{};
    answer.frame.reset();
    if (keep_frame) answer.frame = std::move(lc.frames[a]);
    if (L.found > 0 && t.support >= s.look_min_frames) break;
  }
  std::sort(times.begin(), times.end());
  t.detect_ms = times.empty() ? 0 : times[times.size() / 2];
  t.search_complete = answer.detection.search_complete;
  t.detection_message = answer.detection.message;
  t.selected_candidate = answer.detection.selected;
  return answer;
}

/// Scores the detection stage's answer against the true rim; true if it is the rim.
bool score_detection(const HeldTrialSettings& s, const HeldCell& cell,
                     const HeldTrialScorer& scorer, const Answer& answer, HeldTrial& t) {
  const detect::HeldDetection& used = answer.detection;
  const std::vector<Eigen::Vector3d>& rim = answer.rim;
  t.rim_visible = scorer.rim_visible();
  if (used.status == detect::HeldStatus::Ok) {
    t.rim_error_m = mean_distance_to_closed_polyline(used.abcm_points, rim);
    t.rim_coverage_m = mean_distance_to_closed_polyline(rim, used.abcm_points);
  }
  for (const auto& c : used.candidates) {
    HeldTrial::CandidateScore& sc = t.candidates.emplace_back();
    sc.length_m = c.length_m;
    sc.convex_ratio = c.convex_ratio;
    sc.facing = c.facing;
    sc.length_ok = c.length_ok;
    if (!c.length_ok || c.points.empty()) continue;
    sc.rim_error_m = mean_distance_to_closed_polyline(c.points, rim);
    sc.rim_coverage_m = mean_distance_to_closed_polyline(rim, c.points);
  }
  const detect::LoopShape sh =
      detect::loop_shape(rim, cell.camera.camera().X_world_camera().translation());
  t.rim_openness = sh.openness;
  t.rim_facing = sh.facing;
  auto failed = [&](DetectionFailure f) {
    if (t.rim_visible < 0.5) {
      t.detection_failure = DetectionFailure::Occluded;
      return false;
    }
    t.detection_failure = f;
    t.rim_view = t.rim_openness < s.collapsed_openness ? RimView::Collapsed
                 : t.rim_facing < s.edge_on_facing     ? RimView::EdgeOn
                                                       : RimView::Open;
    return false;
  };
  if (used.status == detect::HeldStatus::NoCycle) return failed(DetectionFailure::NoCycle);
  if (used.status == detect::HeldStatus::NoMatch) return failed(DetectionFailure::NoMatch);
  if (t.rim_error_m > s.rim_tolerance_m || t.rim_coverage_m > s.rim_tolerance_m)
    return failed(DetectionFailure::FalsePositive);
  return true;
}

// --- boundary grasp (4.3.3) by the other hand ---
void boundary_stage(const HeldTrialSettings& s, HeldCell& cell, HeldTrialScorer* scorer,
                    const Hold& hold, HeldTrial& t) {
  Motions m{cell.robot, t};
  const Hand h1 = hold.holding, h2 = hold.free;
  auto failed = [&](BoundaryFailure f) { t.boundary_failure = f; };
  if (!t.boundary.found) return failed(BoundaryFailure::NoSegment);
  const detect::BoundaryGrasp& bg = t.boundary;
  Eigen::Isometry3d before = bg.pre_grasp;
  before.translation() -= s.boundary_standoff_m * bg.approach;
  m.posture(h2, HandPosture::PreGrasp, kOpenHandS);
  if (!m.move(h2, before, kApproachMoveS, "boundary approach", s.free_approach) ||
      !m.move(h2, bg.pre_grasp, kBoundaryPreGraspS, "boundary pre-grasp") ||
      !m.move(h2, bg.grasp, kBoundaryGraspS, "boundary grasp"))
    return failed(BoundaryFailure::Unreachable);
  if (scorer) t.grasp_nearest_m = scorer->nearest_particle(cell.robot.hand_pose(h2));
  m.posture(h2, HandPosture::Grasp, kCloseHandS);
  if (!cell.robot.holding(h2)) return failed(BoundaryFailure::Missed);
  if (scorer) {
    t.grasp_rim_distance_m = scorer->grasp_rim_distance(h2);
    if (t.grasp_rim_distance_m > s.rim_reach_m) return failed(BoundaryFailure::FarFromRim);
  }
  m.posture(h1, HandPosture::PreGrasp, s.release_s);
  if (!cell.robot.holding(h2)) return failed(BoundaryFailure::Dropped);
  t.boundary_ok = true;
}

/// The workcell's truth for one garment trial.
class WorkcellScorer final : public HeldTrialScorer {
 public:
  WorkcellScorer(const sim::Workcell& w, const sim::CellCamera& camera, const std::string& opening)
      : w_(w), camera_(camera) {
    const auto& openings = g().garment.openings;
    if (!opening.empty()) {
      opening_ = -1;
      for (std::size_t i = 0; i < openings.size(); ++i)
        if (openings[i].name == opening) opening_ = static_cast<int>(i);
      require(opening_ >= 0, "run_held_trial: the garment has no opening '", opening, "'");
      fixed_ = true;
    }
  }
  double choose_opening(const detect::InitialGrasp& ig, bool& towards) override {
    const auto& openings = g().garment.openings;
    if (!fixed_) {  // the opening v₁ points to
      double best = -std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < openings.size(); ++i) {
        const double a = (w_.garment_point(g().name, openings[i].name) - ig.mean).dot(ig.v1);
        if (a > best) best = a, opening_ = static_cast<int>(i);
      }
    }
    const Eigen::Vector3d to_open = w_.garment_point(g().name, loop_name()) - ig.mean;
    towards = to_open.head<2>().dot(ig.v1.head<2>()) > 0;
    double L = 0;
    const auto& loop = this->loop();
    const auto& V = g().garment.mesh.vertices;
    for (std::size_t i = 0; i < loop.size(); ++i)
      L += (V[static_cast<std::size_t>(loop[(i + 1) % loop.size()])] -
            V[static_cast<std::size_t>(loop[i])])
               .norm();
    return L;
  }
  bool garment_lifted() const override {
    for (const auto& p : g().cloth->positions())
      if (p.z() < 0.02) return false;
    return true;
  }
  std::vector<Eigen::Vector3d> rim() const override {
    std::vector<Eigen::Vector3d> r;
    for (int i : loop()) r.push_back(g().cloth->positions()[static_cast<std::size_t>(i)]);
    return r;
  }
  double rim_visible() const override {
    const sim::RenderResult& truth = camera_.last_truth();
    std::set<std::uint32_t> seen;
    const std::size_t n = static_cast<std::size_t>(truth.element_id.width()) *
                          static_cast<std::size_t>(truth.element_id.height());
    for (std::size_t i = 0; i < n; ++i)
      if (truth.object_id.data()[i] == g().object_id) seen.insert(truth.element_id.data()[i]);
    int vis = 0;
    for (int i : loop()) vis += seen.count(static_cast<std::uint32_t>(i + 1)) > 0;
    return static_cast<double>(vis) / static_cast<double>(loop().size());
  }
  double nearest_particle(const Eigen::Isometry3d& X) const override {
    double d = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& x : g().cloth->positions())
      d = std::min(d, sim::pinch_distance(X, w_.scene().finger_span, x));
    return d;
  }
  double grasp_rim_distance(Hand hand) const override {
    const auto& V = g().garment.mesh.vertices;
    double near = std::numeric_limits<double>::infinity();
    for (const auto& held : w_.grasps(hand))
      for (int i :
           w_.garments()[static_cast<std::size_t>(held.garment)].cloth->grasp_particles(held.grasp))
        for (int j : loop())
          near = std::min(near,
                          (V[static_cast<std::size_t>(i)] - V[static_cast<std::size_t>(j)]).norm());
    return near;
  }
  double time() const override { return w_.time(); }

 private:
  const sim::GarmentState& g() const { return w_.garments().front(); }
  const std::vector<int>& loop() const {
    return g().garment.openings[static_cast<std::size_t>(opening_)].loop;
  }
  const std::string& loop_name() const {
    return g().garment.openings[static_cast<std::size_t>(opening_)].name;
  }
  const sim::Workcell& w_;
  const sim::CellCamera& camera_;
  int opening_ = 0;
  bool fixed_ = false;
};

}  // namespace

const char* to_string(InitialFailure f) {
  switch (f) {
    case InitialFailure::None:
      return "";
    case InitialFailure::NoGraspPoint:
      return "no_grasp_point";
    case InitialFailure::Unreachable:
      return "unreachable";
    case InitialFailure::NothingInReach:
      return "nothing_in_reach";
    case InitialFailure::Dropped:
      return "dropped";
    case InitialFailure::OnTable:
      return "on_table";
  }
  return "?";
}

const char* to_string(BoundaryFailure f) {
  switch (f) {
    case BoundaryFailure::None:
      return "";
    case BoundaryFailure::NoSegment:
      return "no_segment";
    case BoundaryFailure::Unreachable:
      return "unreachable";
    case BoundaryFailure::Missed:
      return "missed";
    case BoundaryFailure::FarFromRim:
      return "far_from_rim";
    case BoundaryFailure::Dropped:
      return "dropped";
  }
  return "?";
}

std::string detection_failure_name(const HeldTrial& t) {
  std::string what;
  switch (t.detection_failure) {
    case DetectionFailure::None:
      return "";
    case DetectionFailure::Occluded:
      return "occluded";
    case DetectionFailure::NoCycle:
      what = "no_cycle";
      break;
    case DetectionFailure::NoMatch:
      what = "no_match";
      break;
    case DetectionFailure::FalsePositive:
      what = "false_positive";
      break;
  }
  switch (t.rim_view) {
    case RimView::Open:
      return what;
    case RimView::Collapsed:
      return "collapsed_" + what;
    case RimView::EdgeOn:
      return "edge_on_" + what;
  }
  return what;
}

detect::HeldOptions HeldTrialSettings::held_trial_detector() {
  detect::HeldOptions h;
  h.edges.normal_range = 3;
  h.edges.threshold = 0.8;
  h.length_tolerance = 0.25;
  h.min_facing = 0.2;
  h.depth_radius = 4;
  return h;
}

void HeldTrialSettings::validate() const {
  const std::string who = "HeldTrialSettings";
  require(std::isfinite(spacing) && spacing > 0, who, ": spacing must be > 0");
  require(std::isfinite(drop_height) && drop_height >= 0 && std::isfinite(position_jitter) &&
              position_jitter >= 0 && drop_center.allFinite(),
          who, ": drop height and position jitter must be >= 0");
  require(std::isfinite(settle_s) && settle_s > 0 && std::isfinite(hold_settle_s) &&
              hold_settle_s > 0 && std::isfinite(release_s) && release_s > 0,
          who, ": settle, hold and release times must be > 0");
  require(hold_position.allFinite() && hold_position.z() > 0.1, who,
          ": the hold position must be finite and > 0.1 m above the table");
  require(std::isfinite(face_turn_deg) && std::abs(face_turn_deg) <= 90, who,
          ": face turn must lie in [-90, 90] degrees");
  require(std::isfinite(table_cut_m) && table_cut_m > 0, who, ": table cut must be > 0");
  require(std::isfinite(grasp_reach_m) && grasp_reach_m > 0, who, ": grasp reach must be > 0");
  require(std::isfinite(finger_span_m) && finger_span_m >= 0, who, ": finger span ", finger_span_m,
          " must be >= 0");
  require(detect_retries >= 0 && detect_retries <= 8, who, ": detect retries ", detect_retries,
          " must lie in [0, 8]");
  require(std::isfinite(retry_turn_deg) && std::abs(retry_turn_deg) <= 90, who, ": retry turn ",
          retry_turn_deg, " must lie in [-90, 90] degrees");
  require(std::isfinite(retry_shake_m) && retry_shake_m >= 0 && retry_shake_m <= 0.3, who,
          ": retry shake ", retry_shake_m, " must lie in [0, 0.3] m");
  require(std::isfinite(retry_shake_s) && retry_shake_s > 0, who, ": retry shake time ",
          retry_shake_s, " must be > 0");
  require(std::isfinite(boundary_standoff_m) && boundary_standoff_m >= 0, who,
          ": boundary stand-off must be >= 0");
  require(std::isfinite(depth_window_m) && depth_window_m >= 0, who, ": depth window must be >= 0");
  require(roi_half_px > 0 && detect_frames > 0 && average_frames > 0, who,
          ": ROI half size, detection and averaged frames must be > 0");
  require(look_min_frames >= 1 && look_min_frames <= detect_frames, who, ": look_min_frames ",
          look_min_frames, " must lie in [1, detect_frames = ", detect_frames, "]");
  require(consensus_frames >= 1, who, ": consensus_frames ", consensus_frames, " must be >= 1");
  require(std::isfinite(look_agreement_m) && look_agreement_m > 0, who, ": look agreement ",
          look_agreement_m, " must be > 0");
  require(std::isfinite(rim_tolerance_m) && rim_tolerance_m > 0 && std::isfinite(rim_reach_m) &&
              rim_reach_m > 0,
          who, ": rim tolerance and reach must be > 0");
  require(std::isfinite(collapsed_openness) && collapsed_openness >= 0 && collapsed_openness < 1,
          who, ": collapsed openness must lie in [0, 1)");
  require(std::isfinite(edge_on_facing) && edge_on_facing >= 0 && edge_on_facing <= 1, who,
          ": edge-on facing ", edge_on_facing, " must lie in [0, 1]");
  require(std::isfinite(camera_distance_m) && camera_distance_m > 0, who, ": camera distance ",
          camera_distance_m, " m must be > 0");
  require(std::isfinite(camera_elevation_deg) && std::abs(camera_elevation_deg) < 90, who,
          ": camera elevation ", camera_elevation_deg, " must lie in (-90, 90) degrees");
  require(std::isfinite(camera_azimuth_deg) && camera_target.allFinite(), who,
          ": camera azimuth and target must be finite");
  try {
    const robot::DescriptionPattern check(cloth_contact);
  } catch (const InvalidArgument& e) {
    fail(who, ": cloth_contact: ", e.what());
  }
  initial.validate(who);
  held.validate(who);
  boundary.validate(who);
}

HeldTrialSettings held_trial_settings(sim::GarmentKind kind) {
  HeldTrialSettings s;
  s.kind = kind;
  if (kind == sim::GarmentKind::KnitCap) return s;
  // The thesis's selection for the other kinds (the knit cap's tighter length test, facing test
  // and depths along the cycle are for it alone).
  const detect::HeldOptions plain;
  s.held.length_tolerance = plain.length_tolerance;
  s.held.min_facing = plain.min_facing;
  s.held.depth_radius = plain.depth_radius;
  s.dims.clear();
  // The T-shirt-like garment: a child's short-sleeved shirt (the default sweater is an adult's,
  // 1 m round the chest with 55 cm sleeves: larger than the arms' reach over the table).
  if (kind == sim::GarmentKind::Sweater) {
    s.dims = {{"chest_circumference", 0.60},  {"length", 0.38},     {"sleeve_length", 0.10},
              {"sleeve_circumference", 0.26}, {"neck_width", 0.14}, {"neck_depth", 0.05}};
    s.hold_position.z() = 0.45;
    s.camera_target.z() = s.hold_position.z() - 0.3;
  }
  // Long garments: grasped nearer the opening (the cap's eq. 4.15 line would leave a long
  // part hanging below the opening), held higher so that they hang clear of the table, the
  // camera aimed higher to see them.
  if (kind == sim::GarmentKind::Stocking || kind == sim::GarmentKind::LegWarmer) {
    s.initial.line_offset = 1.4;
    s.hold_position.z() = kind == sim::GarmentKind::Stocking ? 0.6 : 0.45;
    s.camera_target.z() = s.hold_position.z() - 0.3;
  }
  if (kind == sim::GarmentKind::Stocking) s.initial.opening_end = detect::OpeningEnd::Narrower;
  return s;
}

sim::SceneDescription held_trial_scene(const HeldTrialSettings& s) {
  sim::SceneDescription sc = sim::default_scene();
  sc.objects.clear();
  sc.candy.count = 0;
  sim::GarmentPlacement p = sc.garments.front();
  p.name = "garment";
  p.kind = s.kind;
  p.options.dims = s.dims;
  p.options.spacing = s.spacing;
  p.material = s.kind == sim::GarmentKind::KnitCap || s.kind == sim::GarmentKind::Stocking
                   ? sim::knit_material()
                   : sim::woven_material();
  p.drop_height = s.drop_height;
  p.position = s.drop_center;
  p.yaw_deg = 0;
  sc.garments = {p};
  sc.grasp_reach = s.grasp_reach_m;
  sc.grasp_touched_layer = s.grasp_touched_layer;
  sc.finger_span = s.finger_span_m;
  sc.cloth_contact = s.cloth_contact;
  sc.kinect_azimuth_deg = s.camera_azimuth_deg;
  sc.kinect_elevation_deg = s.camera_elevation_deg;
  sc.kinect_distance = s.camera_distance_m;
  sc.kinect_target = s.camera_target;
  sc.jitter_position = s.position_jitter;
  sc.jitter_yaw_deg = 180;
  return sc;
}

HeldTrial run_held_trial_on(const HeldTrialSettings& s, HeldCell& cell, HeldTrialScorer* scorer,
                            std::uint64_t seed, bool keep_frame) {
  s.validate();
  require(scorer || s.held.expected_length_m > 0,
          "run_held_trial_on: without a ground truth the opening's length must be given "
          "(held.expected_length_m > 0)");
  HeldTrial t;
  t.seed = seed;
  t.scored = scorer != nullptr;
  auto finish = [&]() -> HeldTrial {
    t.success = t.initial_ok && t.detected && t.boundary_ok;
    if (scorer) t.sim_s = scorer->time();
    return std::move(t);
  };
  const std::optional<Hold> hold = initial_stage(s, cell, scorer, seed, keep_frame, t);
  if (!hold) return finish();
  Answer answer = detection_stage(s, cell, scorer, seed, keep_frame, *hold, t);
  if (keep_frame) {
    t.capture = std::move(answer.frame);
    t.detection = answer.detection;
    t.truth_rim = answer.rim;
  }
  if (scorer) {
    if (!score_detection(s, cell, *scorer, answer, t)) return finish();
  } else if (answer.detection.status != detect::HeldStatus::Ok) {
    t.detection_failure = answer.detection.status == detect::HeldStatus::NoCycle
                              ? DetectionFailure::NoCycle
                              : DetectionFailure::NoMatch;
    return finish();
  }
  t.detected = true;
  boundary_stage(s, cell, scorer, *hold, t);
  return finish();
}

HeldTrial run_held_trial(const HeldTrialSettings& s, std::uint64_t seed, bool keep_frame) {
  s.validate();
  sim::Workcell w(held_trial_scene(s), seed);
  sim::CellRobot robot(w);
  sim::CellCamera camera(w);
  WorkcellScorer scorer(w, camera, s.opening);
  HeldCell cell{robot, camera, w.scene().table_half_size};
  return run_held_trial_on(s, cell, &scorer, seed, keep_frame);
}

std::string to_json(const HeldTrialSettings& s) {
  return fields::fields_to_json(s);
}

void apply_json(HeldTrialSettings& s, const std::string& text, const std::string& source) {
  HeldTrialSettings out = s;
  fields::fields_from_json(out, text, source);
  try {
    out.validate();
  } catch (const InvalidArgument& e) {
    fail(source, ": ", e.what());
  }
  s = std::move(out);
}

std::string to_json(const HeldTrial& t) {
  using nlohmann::json;
  json j;
  j["seed"] = t.seed;
  j["success"] = t.success;
  j["initial"] = {{"ok", t.initial_ok},
                  {"failure", to_string(t.initial_failure)},
                  {"v1_towards_opening", t.v1_towards_opening},
                  {"grasp", json::parse(detect::to_json(t.initial))}};
  j["detection"] = {{"ok", t.detected},
                    {"failure", detection_failure_name(t)},
                    {"frames_ok", t.frames_ok},
                    {"looks", t.looks},
                    {"frame", t.detection_frame},
                    {"support", t.support},
                    {"rim_visible", t.rim_visible},
                    {"rim_openness", t.rim_openness},
                    {"rim_facing", t.rim_facing},
                    {"rim_error_m", t.rim_error_m},
                    {"rim_coverage_m", t.rim_coverage_m},
                    {"detect_ms", t.detect_ms},
                    {"search_complete", t.search_complete},
                    {"message", t.detection_message}};
  json frames = json::array();
  for (const auto& f : t.frames)
    frames.push_back({{"look", f.look},
                      {"frame", f.frame},
                      {"ok", f.ok},
                      {"length_m", f.length_m},
                      {"convex_ratio", f.convex_ratio},
                      {"rim_error_m", f.rim_error_m},
                      {"rim_coverage_m", f.rim_coverage_m},
                      {"openness", f.openness},
                      {"facing", f.facing},
                      {"agreement_m", f.agreement_m}});
  j["detection"]["frames"] = frames;
  json cands = json::array();
  for (const auto& c : t.candidates)
    cands.push_back({{"length_m", c.length_m},
                     {"convex_ratio", c.convex_ratio},
                     {"facing", c.facing},
                     {"length_ok", c.length_ok},
                     {"rim_error_m", c.rim_error_m},
                     {"rim_coverage_m", c.rim_coverage_m}});
  j["detection"]["candidates"] = cands;
  j["detection"]["selected_candidate"] = t.selected_candidate;
  j["boundary"] = {{"ok", t.boundary_ok},
                   {"failure", to_string(t.boundary_failure)},
                   {"grasp_rim_distance_m", t.grasp_rim_distance_m},
                   {"grasp_nearest_m", std::isfinite(t.grasp_nearest_m) ? t.grasp_nearest_m : -1.0},
                   {"grasp", json::parse(detect::to_json(t.boundary))}};
  j["sim_s"] = t.sim_s;
  j["events"] = t.events;
  return j.dump();
}

}  // namespace hemline::task
