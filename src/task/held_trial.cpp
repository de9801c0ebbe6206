#include "hemline/task/held_trial.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "hemline/core/error.hpp"
#include "hemline/core/hash.hpp"
#include "hemline/core/polyline.hpp"
#include "hemline/sim/workcell.hpp"
#include "hemline/vision/depth_edges.hpp"

namespace hemline::task {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kFramePeriod = 1.0 / 15;

// The robot self-filter (thesis 4.1.2): inside one of its link primitives, padded.
bool on_robot(const std::vector<robot::Primitive>& links, const Eigen::Vector3d& p,
              double padding) {
  for (const auto& prim : links)
    if (prim.contains(p, padding)) return true;
  return false;
}

struct Runner {
  const HeldTrialSettings& s;
  sim::Workcell& w;
  HeldTrial& t;
  int opening = 0;

  const sim::GarmentState& g() const { return w.garments().front(); }

  std::vector<Eigen::Vector3d> truth_rim() const {
    std::vector<Eigen::Vector3d> r;
    for (int i : g().garment.openings[static_cast<std::size_t>(opening)].loop)
      r.push_back(g().cloth->positions()[static_cast<std::size_t>(i)]);
    return r;
  }
  double rim_rest_length() const {
    const auto& loop = g().garment.openings[static_cast<std::size_t>(opening)].loop;
    const auto& V = g().garment.mesh.vertices;
    double L = 0;
    for (std::size_t i = 0; i < loop.size(); ++i)
      L += (V[static_cast<std::size_t>(loop[(i + 1) % loop.size()])] -
            V[static_cast<std::size_t>(loop[i])])
               .norm();
    return L;
  }
  bool lifted() const {
    for (const auto& p : g().cloth->positions())
      if (p.z() < 0.02) return false;
    return true;
  }
  bool holding(robot::Hand h) const {
    for (const auto& gr : w.grasps(h))
      if (g().cloth->grasp_status(gr.grasp).active) return true;
    return false;
  }
  // Moves and waits; false (event recorded) if refused or stopped early.
  /// free: a joint-space move (move_hand_free), else the straight line.
  bool move(robot::Hand h, const Eigen::Isometry3d& X, double duration, const std::string& what,
            bool free = false) {
    const robot::MotionResult r =
        free ? w.robot().move_hand_free(h, X, duration) : w.robot().move_hand(h, X, duration);
    if (!r.accepted) {
      t.events.push_back(what + ": refused (" + r.message + ")");
      return false;
    }
    w.settle_motions(duration + 5.0);
    const std::string err = w.robot().motion_error(h);
    if (!err.empty()) {
      t.events.push_back(what + ": stopped (" + err + ")");
      return false;
    }
    return true;
  }
  void posture(robot::Hand h, robot::HandPosture p, double wait) {
    w.robot().set_posture(h, p);
    w.step(wait);
  }
};

}  // namespace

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
  initial.validate(who);
  held.validate(who);
  boundary.validate(who);
}

HeldTrialSettings held_trial_settings(sim::GarmentKind kind) {
  HeldTrialSettings s;
  s.kind = kind;
  // A garment 1.3–1.5 m from the Kinect: normals over ±3 px and a cosine threshold of 0.8 (a
  // sweep over 10 knit-cap trials: 40 % detected vs 0–30 % for ±2 px / 0.89, ±4 px).
  s.held.edges.normal_range = 3;
  s.held.edges.threshold = 0.8;
  if (kind == sim::GarmentKind::KnitCap) s.dims = {{"height", 0.30}};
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
  s.initial.opening_end =
      kind == sim::GarmentKind::Stocking ? detect::OpeningEnd::Narrower : detect::OpeningEnd::Wider;
  // The knit cap (the thesis's evaluation garment): the trial knows the opening's rest length, so
  // its length test is tighter than the detector's generic ±50 %: the commonest false positive, a
  // piece of the rim 0.26–0.33 m long (of 0.5 m), fails it, and the robot looks again from a
  // turned hold (+45°, −45°, +90°, −90°). Measured (seeds 1–150): 92/150 overall with one look at
  // ±50 %, 106/150 so (the looks then unshaken).
  // And, since it looks again, only cycles whose points face the camera (|cos| ≥ 0.2, within 78°
  // of facing it): an edge-on cycle is most often a near rim joined to a far fold, and the next
  // look may show the rim. Seeds 1–150: 116/150 against 109 without the test. With one look a
  // rejection leaves nothing: seeds 1–50, stocking 27 vs 28, T-shirt-like 6 vs 7 (true rims hanging
  // nearly edge-on, rejected), leg warmer 1 and glove 0 either way — not for them.
  // And the 3-D output's depths along the cycle within 2 … 4 px (detect::cycle_depths): the
  // cycle's thick-edge skeleton runs beside the rim's lip for stretches, where p* within 2 px is
  // the far surface and the 1 cm points miss the rim. Seeds 1–50 / 51–100 / 101–150: 43 / 37 /
  // 39 = 119/150 against 40 / 38 / 38 = 116 (the plain nearest pixel within 4 px: 43 / 35 / 38).
  // Not for the others (seeds 1–50: stocking 28, leg warmer 1, T-shirt-like 6 vs 7, glove 0).
  // Every garment: up to 4 more looks while none found an opening, each after a shake (lifted
  // 10 cm and lowered, 0.25 s each way) and a turn: the turn alone leaves the garment hanging in
  // the folds that hid its rim; shaken, it falls anew. Knit cap seeds 1–50 / 51–100 / 101–150:
  // 47 / 43 / 45 = 135/150 against 43 / 37 / 39 = 119 with unshaken looks. The others, seeds
  // 1–50, against one look: stocking 35 vs 28 (seeds 51–100: 25 vs 24), leg warmer 6 vs 1,
  // T-shirt-like 8 vs 7, glove 1 vs 0 (unshaken looks had cost the stocking 2).
  s.detect_retries = 4;
  s.retry_shake_m = 0.1;
  if (kind == sim::GarmentKind::KnitCap) {
    s.held.length_tolerance = 0.25;
    s.held.min_facing = 0.2;
    s.held.depth_radius = 4;
  }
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

HeldTrial run_held_trial(const HeldTrialSettings& s, std::uint64_t seed, bool keep_frame) {
  s.validate();
  HeldTrial t;
  t.seed = seed;
  sim::Workcell w(held_trial_scene(s), seed);
  Runner r{s, w, t};
  const auto& openings = r.g().garment.openings;
  if (!s.opening.empty()) {
    r.opening = -1;
    for (std::size_t i = 0; i < openings.size(); ++i)
      if (openings[i].name == s.opening) r.opening = static_cast<int>(i);
    require(r.opening >= 0, "run_held_trial: the garment has no opening '", s.opening, "'");
  }
  const Camera& cam = w.kinect().camera();
  const Eigen::Vector3d cam_pos = cam.X_world_camera().translation();
  auto finish = [&]() -> HeldTrial {
    t.success = t.initial_ok && t.detected && t.boundary_ok;
    t.sim_s = w.time();
    return std::move(t);
  };

  // --- initial grasp (4.3.1) ---
  w.step(s.settle_s);
  sim::KinectCapture cap;
  w.capture(splitmix64(seed + 101), cap);
  if (keep_frame) t.initial_capture = cap;
  // The garment segment (thesis 4.1.2): above the table (3σ of the Kinect's noise there),
  // within its bounds, and not the robot (self-filter: its links' primitives, padded 2 cm).
  std::vector<Eigen::Vector3d> pts;
  const Eigen::Vector2d half = w.scene().table_half_size;
  const std::vector<robot::Primitive> robot = w.robot().collision_primitives();
  for (const auto& p : cap.frame.cloud.xyz()) {
    if (!p.allFinite()) continue;
    const Eigen::Vector3d q = p.cast<double>();
    if (q.z() <= s.table_cut_m || std::abs(q.x()) >= half.x() - 0.02 ||
        std::abs(q.y()) >= half.y() - 0.02)
      continue;
    if (!on_robot(robot, q, 0.02)) pts.push_back(q);
  }
  if (pts.size() < 10) {
    t.initial_failure = "no_grasp_point";
    t.events.push_back("initial: only " + std::to_string(pts.size()) + " garment points");
    return finish();
  }
  t.initial = detect::initial_grasp(pts, s.initial);
  if (s.opening.empty()) {  // the opening v₁ points to
    double best = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < openings.size(); ++i) {
      const double a =
          (w.garment_point("garment", openings[i].name) - t.initial.mean).dot(t.initial.v1);
      if (a > best) best = a, r.opening = static_cast<int>(i);
    }
  }
  {
    const std::string& name = openings[static_cast<std::size_t>(r.opening)].name;
    const Eigen::Vector3d to_open = w.garment_point("garment", name) - t.initial.mean;
    t.v1_towards_opening = to_open.head<2>().dot(t.initial.v1.head<2>()) > 0;
  }
  if (!t.initial.found) {
    t.initial_failure = "no_grasp_point";
    t.events.push_back("initial: " + t.initial.message);
    return finish();
  }
  const robot::Hand h1 = t.initial.hand, h2 = robot::other(h1);
  r.posture(h1, robot::HandPosture::PreGrasp, 0.1);
  if (!r.move(h1, t.initial.pre_grasp, 2.0, "pre-grasp") ||
      !r.move(h1, t.initial.grasp, 0.8, "grasp")) {
    t.initial_failure = "unreachable";
    return finish();
  }
  r.posture(h1, robot::HandPosture::Grasp, 0.3);
  if (!r.holding(h1)) {
    t.initial_failure = "nothing_in_reach";
    return finish();
  }
  // Post-grasp: the opening's side faces the camera, turned towards the free hand.
  // The hold position on the holding hand's side (y mirrored for the right hand).
  const Eigen::Vector3d hold(s.hold_position.x(),
                             (h1 == robot::Hand::Left ? 1.0 : -1.0) * s.hold_position.y(),
                             s.hold_position.z());
  Eigen::Vector3d face = cam_pos - hold;
  face.z() = 0;
  const double turn = (h2 == robot::Hand::Left ? 1.0 : -1.0) * s.face_turn_deg * kPi / 180;
  face = Eigen::AngleAxisd(turn, Eigen::Vector3d::UnitZ()) * face;
  const Eigen::Isometry3d post = detect::post_grasp_pose(t.initial, hold, face);
  if (!r.move(h1, post, 2.5, "post-grasp")) {
    t.initial_failure = "unreachable";
    return finish();
  }
  r.posture(h1, robot::HandPosture::PostGrasp, s.hold_settle_s);
  if (!r.holding(h1)) {
    t.initial_failure = "dropped";
    return finish();
  }
  if (!r.lifted()) {
    t.initial_failure = "on_table";
    return finish();
  }
  t.initial_ok = true;

  // --- detection (4.3.2) over several frames, feeding the boundary grasp planner (4.3.3) ---
  detect::HeldOptions ho = s.held;
  if (ho.expected_length_m == 0) ho.expected_length_m = r.rim_rest_length();
  const Eigen::Vector3d robot_point(w.robot().base().translation().x(),
                                    w.robot().base().translation().y(), s.hold_position.z());
  detect::BoundaryGraspPlanner planner(h2, robot_point, cam_pos, s.boundary);
  auto reachable = [&](const detect::BoundaryGrasp& g) {
    Eigen::Isometry3d before = g.pre_grasp;
    before.translation() -= s.boundary_standoff_m * g.approach;
    const sim::SimRobot& arm = w.robot();
    return arm.reachable(h2, before) && arm.reachable(h2, g.pre_grasp) &&
           arm.reachable(h2, g.grasp);
  };
  std::vector<double> times;
  // The trial's detection, scored against the true rim at its frame: of the look's frames that
  // found an opening, the one whose 1 cm points agree (within look_agreement_m) with the most
  // others (ties: the latest) if at least consensus_frames agree with it (one frame's cycle can
  // close across a fold that the others' do not), else the latest of them; the look's last
  // frame if none found one. The boundary grasp planner sees the frames that agree with it, in
  // order (4.3.3: segments over several frames).
  struct OkFrame {
    int frame = 0;
    detect::HeldDetection detection;
    std::vector<Eigen::Vector3d> rim;
    std::optional<sim::KinectCapture> capture;
  };
  std::vector<OkFrame> look_ok;  // the look's frames with a detection
  detect::HeldDetection used;
  std::vector<Eigen::Vector3d> used_rim;
  std::optional<sim::KinectCapture> used_cap;
  vision::DepthAverager avg(s.average_frames);
  BinaryImage robot_px;
  // A look is the answer when its chosen frame has look_min_frames − 1 agreeing others; else
  // (and when no frame found an opening) the next look from a turned hold (re-presentation):
  // the holding hand turns about the vertical by ±retry_turn_deg, ±2·… in turn, settles, and the
  // detection starts over (averaging, the planner's segments). The last look is the answer
  // whatever it found.
  const int frames_per_look = s.average_frames - 1 + s.detect_frames;
  bool accepted = false;
  for (int k = 0; k < frames_per_look * (s.detect_retries + 1); ++k) {
    if (k > 0 && k % frames_per_look == 0) {
      if (accepted) break;
      const int look = k / frames_per_look;
      const double angle =
          (look % 2 == 1 ? 1.0 : -1.0) * ((look + 1) / 2) * s.retry_turn_deg * kPi / 180;
      Eigen::Isometry3d turned = post;
      turned.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::UnitZ()) * post.linear();
      if (s.retry_shake_m > 0) {
        Eigen::Isometry3d up = w.robot().hand_pose(h1);
        up.translation().z() += s.retry_shake_m;
        Eigen::Isometry3d down = w.robot().hand_pose(h1);
        if (r.move(h1, up, s.retry_shake_s, "shake up"))
          r.move(h1, down, s.retry_shake_s, "shake down");
      }
      if (!r.move(h1, turned, 1.5, "re-presentation")) {  // a turn it cannot make: the next
        k += frames_per_look - 1;
        continue;
      }
      w.step(s.hold_settle_s);
      avg.reset();
      t.looks = look + 1;
    }
    w.step(kFramePeriod);
    w.capture(splitmix64(seed + 1000 + static_cast<std::uint64_t>(k)), cap);
    avg.add(cap.frame.depth);
    if (k % frames_per_look < s.average_frames - 1) continue;
    const Eigen::Vector3d hand = w.robot().hand_pose(h1).translation();
    const Eigen::Vector2d uv = cam.project_world(hand);
    if (s.depth_window_m > 0)
      ho.max_depth_m = (cam.X_world_camera().isometry().inverse() * hand).z() + s.depth_window_m;
    if (uv.allFinite()) {
      const int W = cam.intrinsics().width, H = cam.intrinsics().height;
      PixelBox box{std::clamp(static_cast<int>(uv.x()) - s.roi_half_px, 0, W - 1),
                   std::clamp(static_cast<int>(uv.y()) - s.roi_half_px / 3, 0, H - 1),
                   std::clamp(static_cast<int>(uv.x()) + s.roi_half_px, 1, W),
                   std::clamp(static_cast<int>(uv.y()) + 2 * s.roi_half_px, 1, H)};
      if (box.u0 < box.u1 && box.v0 < box.v1) ho.roi = box;
    }
    // Self-filter (thesis 4.1.2): pixels of the robot (inside its padded link primitives, grown
    // by 2 px) are not the garment.
    const std::vector<robot::Primitive> links = w.robot().collision_primitives();
    const int W = cam.intrinsics().width, H = cam.intrinsics().height;
    robot_px = BinaryImage(W, H, 0);
    const PixelBox all{0, 0, W, H};
    const PixelBox& b = ho.roi ? *ho.roi : all;
    for (int v = b.v0; v < b.v1; ++v)
      for (int u = b.u0; u < b.u1; ++u) {
        const Eigen::Vector3f& p = cap.frame.cloud.xyz(u, v);
        if (!p.allFinite() || !on_robot(links, p.cast<double>(), 0.015)) continue;
        for (int dv = -2; dv <= 2; ++dv)
          for (int du = -2; du <= 2; ++du)
            if (robot_px.contains(u + du, v + dv)) robot_px(u + du, v + dv) = 1;
      }
    detect::HeldDetection det = detect::detect_held(avg.mean(), cam, ho, &robot_px);
    times.push_back(det.total_ms);
    const bool ok = det.status == detect::HeldStatus::Ok;
    const int frame = k % frames_per_look - (s.average_frames - 1);
    HeldTrial::LookFrame& lf = t.frames.emplace_back();
    lf.look = t.looks - 1;
    lf.frame = frame;
    lf.ok = ok;
    if (frame == 0) look_ok.clear();
    if (ok) {
      OkFrame& of = look_ok.emplace_back();
      of.frame = frame;
      of.rim = r.truth_rim();
      lf.length_m = det.length_m;
      lf.convex_ratio = det.convex_ratio;
      lf.rim_error_m = mean_distance_to_closed_polyline(det.abcm_points, of.rim);
      lf.rim_coverage_m = mean_distance_to_closed_polyline(of.rim, det.abcm_points);
      const detect::LoopShape sh = detect::loop_shape(det.abcm_points, cam_pos);
      lf.openness = sh.openness;
      lf.facing = sh.facing;
      for (std::size_t i = 0; i + 1 < look_ok.size(); ++i)
        lf.agreement_m.push_back(
            detect::loop_disagreement_m(det.abcm_points, look_ok[i].detection.abcm_points));
      of.detection = std::move(det);
      if (keep_frame) of.capture = cap;
    }
    if (frame < s.detect_frames - 1) continue;
    // The look's last frame: its answer.
    t.frames_ok = static_cast<int>(look_ok.size());
    if (look_ok.empty()) {
      t.support = 0;
      used = std::move(det);
      used_rim = r.truth_rim();
      t.detection_frame = frame;
      if (keep_frame) used_cap = cap;
      continue;
    }
    std::vector<std::vector<Eigen::Vector3d>> loops;
    for (const OkFrame& o : look_ok) loops.push_back(o.detection.abcm_points);
    const detect::LookAnswer answer =
        detect::look_answer(loops, s.look_agreement_m, s.consensus_frames);
    const std::size_t best = static_cast<std::size_t>(answer.index);
    planner.reset();
    for (int i : answer.agreeing) {
      const auto& l = loops[static_cast<std::size_t>(i)];
      t.boundary = s.boundary_reach_check ? planner.update(l, reachable) : planner.update(l);
    }
    t.support = static_cast<int>(answer.agreeing.size());
    OkFrame& chosen = look_ok[best];
    used = std::move(chosen.detection);
    used_rim = std::move(chosen.rim);
    t.detection_frame = chosen.frame;
    used_cap = std::move(chosen.capture);
    accepted = t.support >= s.look_min_frames;
  }
  std::sort(times.begin(), times.end());
  t.detect_ms = times[times.size() / 2];
  t.search_complete = used.search_complete;
  t.detection_message = used.message;
  const std::vector<Eigen::Vector3d>& rim = used_rim;
  {
    std::set<std::uint32_t> seen;
    const std::size_t n = static_cast<std::size_t>(cap.truth.element_id.width()) *
                          static_cast<std::size_t>(cap.truth.element_id.height());
    for (std::size_t i = 0; i < n; ++i)
      if (cap.truth.object_id.data()[i] == r.g().object_id)
        seen.insert(cap.truth.element_id.data()[i]);
    int vis = 0;
    for (int i : openings[static_cast<std::size_t>(r.opening)].loop)
      vis += seen.count(static_cast<std::uint32_t>(i + 1)) > 0;
    t.rim_visible = static_cast<double>(vis) / static_cast<double>(rim.size());
  }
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
  t.selected_candidate = used.selected;
  if (keep_frame) {
    t.capture = std::move(used_cap);
    t.detection = used;
    t.truth_rim = rim;
  }
  {
    const detect::LoopShape sh = detect::loop_shape(rim, cam_pos);
    t.rim_openness = sh.openness;
    t.rim_facing = sh.facing;
  }
  auto failure = [&](const std::string& what) {
    if (t.rim_visible < 0.5) return std::string("occluded");
    if (t.rim_openness < s.collapsed_openness) return "collapsed_" + what;
    if (t.rim_facing < s.edge_on_facing) return "edge_on_" + what;
    return what;
  };
  if (used.status != detect::HeldStatus::Ok) {
    t.detection_failure = failure(detect::to_string(used.status));
    return finish();
  }
  if (t.rim_error_m > s.rim_tolerance_m || t.rim_coverage_m > s.rim_tolerance_m) {
    t.detection_failure = failure("false_positive");
    return finish();
  }
  t.detected = true;

  // --- boundary grasp (4.3.3) by the other hand ---
  if (!t.boundary.found) {
    t.boundary_failure = "no_segment";
    return finish();
  }
  const detect::BoundaryGrasp& bg = t.boundary;
  Eigen::Isometry3d before = bg.pre_grasp;
  before.translation() -= s.boundary_standoff_m * bg.approach;
  r.posture(h2, robot::HandPosture::PreGrasp, 0.1);
  if (!r.move(h2, before, 2.5, "boundary approach", s.free_approach) ||
      !r.move(h2, bg.pre_grasp, 0.8, "boundary pre-grasp") ||
      !r.move(h2, bg.grasp, 1.0, "boundary grasp")) {
    t.boundary_failure = "unreachable";
    return finish();
  }
  const Eigen::Isometry3d pinch = w.robot().hand_pose(h2);
  t.grasp_nearest_m = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& x : r.g().cloth->positions())
    t.grasp_nearest_m =
        std::min(t.grasp_nearest_m, sim::pinch_distance(pinch, w.scene().finger_span, x));
  r.posture(h2, robot::HandPosture::Grasp, 0.3);
  if (!r.holding(h2)) {
    t.boundary_failure = "missed";
    return finish();
  }
  // How near the rim (on the rest shape) the particles the hand took lie.
  const auto& V = r.g().garment.mesh.vertices;
  double near_rim = std::numeric_limits<double>::infinity();
  for (const auto& held : w.grasps(h2))
    for (int i :
         w.garments()[static_cast<std::size_t>(held.garment)].cloth->grasp_particles(held.grasp))
      for (int j : openings[static_cast<std::size_t>(r.opening)].loop)
        near_rim = std::min(
            near_rim, (V[static_cast<std::size_t>(i)] - V[static_cast<std::size_t>(j)]).norm());
  t.grasp_rim_distance_m = near_rim;
  if (near_rim > s.rim_reach_m) {
    t.boundary_failure = "far_from_rim";
    return finish();
  }
  r.posture(h1, robot::HandPosture::PreGrasp, s.release_s);
  if (!r.holding(h2)) {
    t.boundary_failure = "dropped";
    return finish();
  }
  t.boundary_ok = true;
  return finish();
}

std::string to_json(const HeldTrialSettings& s) {
  using nlohmann::json;
  auto vec = [](const auto& v) {
    json a = json::array();
    for (int i = 0; i < v.size(); ++i) a.push_back(v[i]);
    return a;
  };
  auto edges = [](const vision::DepthEdgeOptions& e) {
    return json{{"median", e.median},           {"normal_range", e.normal_range},
                {"angle_range", e.angle_range}, {"threshold", e.threshold},
                {"jump_factor", e.jump_factor}, {"threads", e.threads}};
  };
  const detect::HeldOptions& h = s.held;
  json extra = json::array();
  for (const auto& e : h.extra_edges) extra.push_back(edges(e));
  json held = {{"edges", edges(h.edges)},
               {"extra_edges", extra},
               {"roi", h.roi ? json{h.roi->u0, h.roi->v0, h.roi->u1, h.roi->v1} : json()},
               {"max_depth_m", h.max_depth_m},
               {"expected_length_m", h.expected_length_m},
               {"length_tolerance", h.length_tolerance},
               {"search_radius", h.search_radius},
               {"depth_radius", h.depth_radius},
               {"side_offset", h.side_offset},
               {"min_convex_ratio", h.min_convex_ratio},
               {"length_weight", h.length_weight},
               {"min_cycle_px", h.min_cycle_px},
               {"min_facing", h.min_facing},
               {"close_gaps_px", h.close_gaps_px},
               {"fill_holes_px", h.fill_holes_px},
               {"prefilter_min_edge_px", h.prefilter_min_edge_px},
               {"prefilter_min_ratio", h.prefilter_min_ratio},
               {"max_cycles", h.limits.max_cycles},
               {"max_paths", h.limits.max_paths},
               {"abcm_spacing_m", h.abcm_spacing_m},
               {"corners",
                {{"sigma", h.corners.sigma},
                 {"threshold_ratio", h.corners.threshold_ratio},
                 {"max_angle_deg", h.corners.max_angle_deg},
                 {"min_curvature", h.corners.min_curvature},
                 {"angle_support", h.corners.angle_support}}}};
  const detect::InitialGraspOptions& i = s.initial;
  const detect::BoundaryGraspOptions& b = s.boundary;
  json dims = json::object();
  for (const auto& [k, v] : s.dims) dims[k] = v;
  return json{{"kind", sim::to_string(s.kind)},
              {"dims", dims},
              {"spacing", s.spacing},
              {"opening", s.opening},
              {"drop_height", s.drop_height},
              {"position_jitter", s.position_jitter},
              {"drop_center", vec(s.drop_center)},
              {"settle_s", s.settle_s},
              {"table_cut_m", s.table_cut_m},
              {"grasp_reach_m", s.grasp_reach_m},
              {"grasp_touched_layer", s.grasp_touched_layer},
              {"finger_span_m", s.finger_span_m},
              {"cloth_contact", s.cloth_contact},
              {"camera_azimuth_deg", s.camera_azimuth_deg},
              {"camera_elevation_deg", s.camera_elevation_deg},
              {"camera_distance_m", s.camera_distance_m},
              {"camera_target", vec(s.camera_target)},
              {"initial",
               {{"up", vec(i.up)},
                {"left", vec(i.left)},
                {"line_distance_m", i.line_distance_m},
                {"line_offset", i.line_offset},
                {"pre_grasp_m", i.pre_grasp_m},
                {"grasp_depth_m", i.grasp_depth_m},
                {"opening_end", detect::to_string(i.opening_end)},
                {"end_fraction", i.end_fraction}}},
              {"hold_position", vec(s.hold_position)},
              {"face_turn_deg", s.face_turn_deg},
              {"hold_settle_s", s.hold_settle_s},
              {"held", held},
              {"roi_half_px", s.roi_half_px},
              {"depth_window_m", s.depth_window_m},
              {"detect_frames", s.detect_frames},
              {"average_frames", s.average_frames},
              {"detect_retries", s.detect_retries},
              {"retry_turn_deg", s.retry_turn_deg},
              {"retry_shake_m", s.retry_shake_m},
              {"retry_shake_s", s.retry_shake_s},
              {"look_agreement_m", s.look_agreement_m},
              {"consensus_frames", s.consensus_frames},
              {"look_min_frames", s.look_min_frames},
              {"boundary",
               {{"segment_length_m", b.segment_length_m},
                {"alpha_curv", b.alpha_curv},
                {"alpha_dist", b.alpha_dist},
                {"alpha_orient", b.alpha_orient},
                {"grasp_distance_m", b.grasp_distance_m},
                {"max_approach_tilt_deg", b.max_approach_tilt_deg},
                {"up", vec(b.up)},
                {"plane_inlier_m", b.plane_inlier_m},
                {"plane_iterations", b.plane_iterations},
                {"seed", b.seed}}},
              {"boundary_standoff_m", s.boundary_standoff_m},
              {"boundary_reach_check", s.boundary_reach_check},
              {"free_approach", s.free_approach},
              {"rim_tolerance_m", s.rim_tolerance_m},
              {"collapsed_openness", s.collapsed_openness},
              {"edge_on_facing", s.edge_on_facing},
              {"rim_reach_m", s.rim_reach_m},
              {"release_s", s.release_s}}
      .dump(1);
}

std::string to_json(const HeldTrial& t) {
  using nlohmann::json;
  json j;
  j["seed"] = t.seed;
  j["success"] = t.success;
  j["initial"] = {{"ok", t.initial_ok},
                  {"failure", t.initial_failure},
                  {"v1_towards_opening", t.v1_towards_opening},
                  {"grasp", json::parse(detect::to_json(t.initial))}};
  j["detection"] = {{"ok", t.detected},
                    {"failure", t.detection_failure},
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
                   {"failure", t.boundary_failure},
                   {"grasp_rim_distance_m", t.grasp_rim_distance_m},
                   {"grasp_nearest_m", std::isfinite(t.grasp_nearest_m) ? t.grasp_nearest_m : -1.0},
                   {"grasp", json::parse(detect::to_json(t.boundary))}};
  j["sim_s"] = t.sim_s;
  j["events"] = t.events;
  return j.dump();
}

}  // namespace hemline::task
