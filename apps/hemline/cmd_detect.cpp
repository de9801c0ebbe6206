// hemline detect spread: opening detection on a spread garment (thesis 4.2) for one recorded
// frame; hemline detect study: the simulated test set (Table 4.2 format).
#include <chrono>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/detect/figures.hpp"
#include "hemline/detect/grasp.hpp"
#include "hemline/detect/held.hpp"
#include "hemline/detect/look.hpp"
#include "hemline/detect/spread.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/output.hpp"
#include "hemline/io/sequence.hpp"
#include "hemline/robot/robot.hpp"
#include "hemline/task/spread_study.hpp"
#include "hemline/vision/depth_edges.hpp"

namespace hemline::cli {

namespace {

// An edge setting from "R/T" or "R/T/J" (normal range px / cosine threshold / jump factor; the
// rest as `e`).
vision::DepthEdgeOptions parse_edge_setting(const std::string& spec, vision::DepthEdgeOptions e,
                                            const std::string& who) {
  std::vector<std::string> parts{""};
  for (char c : spec)
    if (c == '/')
      parts.emplace_back();
    else
      parts.back().push_back(c);
  auto fail = [&] {
    throw InvalidArgument(to_message(who, ": edge setting '", spec,
                                     "' is not R/T or R/T/J (normal range px / cosine threshold "
                                     "/ jump factor), e.g. 2/0.89"));
  };
  if (parts.size() < 2 || parts.size() > 3) fail();
  try {
    std::size_t n = 0;
    e.normal_range = std::stoi(parts[0], &n);
    if (n != parts[0].size()) fail();
    e.threshold = std::stod(parts[1], &n);
    if (n != parts[1].size()) fail();
    if (parts.size() == 3) {
      e.jump_factor = std::stod(parts[2], &n);
      if (n != parts[2].size()) fail();
    }
  } catch (const std::logic_error&) {  // stoi/stod: no number or out of range
    fail();
  }
  e.validate(to_message(who, ": edge setting '", spec, "'"));
  return e;
}

}  // namespace

void HeldDetectorFlags::add(CLI::App* cmd, const detect::HeldOptions* shown) {
  // " (default V)" from `shown`, else " (default: the trial's)".
  auto d = [&](auto value) {
    std::ostringstream os;
    os << value;
    return shown ? " (default " + os.str() + ")" : std::string(" (default: the trial's)");
  };
  const detect::HeldOptions v = shown ? *shown : detect::HeldOptions{};  // values for the help
  cmd->add_option("--normal-range", normal_range,
                  "Edge normals from points this many px away" + d(v.edges.normal_range));
  cmd->add_option("--angle-range", angle_range,
                  "Edge normals compared this many px away" + d(v.edges.angle_range));
  cmd->add_option("--threshold", threshold,
                  "Edge where the mean normal cosine is below" + d(v.edges.threshold));
  cmd->add_option("--jump-factor", jump_factor,
                  "Depth jumps > this times the depth split surfaces in the edge detector (0 = "
                  "the plain detector)" +
                      d(v.edges.jump_factor));
  cmd->add_option("--close-gaps", close_gaps,
                  "Grow edges by this many px before thinning (bridges gaps)" + d(v.close_gaps_px));
  cmd->add_option("--length-tolerance", length_tolerance,
                  "Cycles within this relative tolerance of the expected length are candidates" +
                      d(v.length_tolerance));
  cmd->add_option("--length-weight", length_weight,
                  "Rank convex-enough cycles by ratio - this * |length / expected - 1| (0 = the "
                  "best ratio, the thesis)" +
                      d(v.length_weight));
  cmd->add_option("--min-facing", min_facing,
                  "Select only cycles whose 3-D points face the camera at least this much (|cos| "
                  "of their plane's normal to the view ray; 0 = no test, the thesis)" +
                      d(v.min_facing));
  cmd->add_option("--depth-radius", depth_radius,
                  "The selected cycle's 3-D output takes its pixels' depths chosen along it "
                  "within the search radius (2 px) ... this many px (-1 = the search radius, the "
                  "thesis's p*)" +
                      d(v.depth_radius));
  cmd->add_option("--extra-edges", extra_edges,
                  "More edge settings R/T[/J] (normal range px / cosine threshold / jump factor) "
                  "whose cycles are candidates too, e.g. 2/0.89; 'none' = none" +
                      d("none"));
}

void HeldDetectorFlags::apply(detect::HeldOptions& o) const {
  if (normal_range) o.edges.normal_range = *normal_range;
  if (angle_range) o.edges.angle_range = *angle_range;
  if (threshold) o.edges.threshold = *threshold;
  if (jump_factor) o.edges.jump_factor = *jump_factor;
  if (close_gaps) o.close_gaps_px = *close_gaps;
  if (length_tolerance) o.length_tolerance = *length_tolerance;
  if (length_weight) o.length_weight = *length_weight;
  if (min_facing) o.min_facing = *min_facing;
  if (depth_radius) o.depth_radius = *depth_radius;
  if (extra_edges) {
    o.extra_edges.clear();
    for (const std::string& e : *extra_edges)
      if (e != "none") o.extra_edges.push_back(parse_edge_setting(e, o.edges, "--extra-edges"));
  }
}

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct DetectOpts {
  std::string templates = "thesis";
  std::string table;  // empty: RANSAC; "z" = the world's z = 0 plane; or "nx,ny,nz,d"
  bool no_grabcut = false;
  std::optional<int> band;  // unset: the detector's default
  std::optional<double> scale, max_distance;
  bool table_edge = false;
  bool css_only = false;
};

vision::Plane plane_of(const std::string& s) {
  if (s == "z") return {};
  std::stringstream ss(s);
  std::vector<double> v;
  std::string tok;
  while (std::getline(ss, tok, ',')) {
    try {
      v.push_back(std::stod(tok));
    } catch (...) {
      fail("--table '", s, "': expected z or nx,ny,nz,d");
    }
  }
  require(v.size() == 4, "--table '", s, "': expected z or nx,ny,nz,d (4 numbers)");
  const Eigen::Vector3d n(v[0], v[1], v[2]);
  require(n.allFinite() && n.norm() > 0 && std::isfinite(v[3]), "--table '", s,
          "': the normal must be finite and non-zero");
  return {n.normalized(), v[3] / n.norm()};
}

detect::SpreadDetectorOptions detector_options(const DetectOpts& o) {
  detect::SpreadDetectorOptions d;
  d.templates = detect::templates_by_name(o.templates);
  if (!o.table.empty()) d.table = plane_of(o.table);
  d.segmentation.grabcut = !o.no_grabcut;
  if (o.band) d.segmentation.band_px = *o.band;
  if (o.scale) d.segmentation.scale = *o.scale;
  if (o.max_distance) d.max_match_distance = *o.max_distance;
  if (o.table_edge) d.edge_height = detect::EdgeHeight::Table;
  d.refine_corners = !o.css_only;
  return d;
}

void add_detector_flags(CLI::App* cmd, DetectOpts& o) {
  cmd->add_option("--templates", o.templates,
                  "thesis (leg_warmer, pants, sweater; default), all, a directory, or a comma list "
                  "of template names/files");
  cmd->add_option(
      "--table", o.table,
      "Table plane: z (the world's z = 0, from the calibration) or nx,ny,nz,d; default: "
      "RANSAC fit");
  cmd->add_flag("--no-grabcut", o.no_grabcut, "Depth pre-segmentation only");
  const detect::SpreadDetectorOptions d;  // the defaults shown
  cmd->add_option("--band", o.band,
                  "GrabCut band around the depth boundary (px; 0 = whole box; default " +
                      std::to_string(d.segmentation.band_px) + ")");
  std::ostringstream scale, distance;
  scale << d.segmentation.scale;
  distance << d.max_match_distance;
  cmd->add_option("--scale", o.scale,
                  "GrabCut image scale in (0, 1] (default " + scale.str() +
                      "; 1 = full resolution, ~5x slower)");
  cmd->add_flag("--edge-on-table", o.table_edge,
                "Intersect the outline's rays with the table itself (thesis) instead of the "
                "plane at the measured edge height");
  cmd->add_flag("--css-corners", o.css_only,
                "Polygon vertices at the CSS corner samples (thesis), without line-fit refinement");
  cmd->add_option(
      "--max-distance", o.max_distance,
      "Largest turning-function distance still classified (default " + distance.str() + ")");
}

}  // namespace

void add_detect(CLI::App& app) {
  auto* detect =
      app.add_subcommand("detect", "Opening detection (thesis 4.2 spread on a table, 4.3 held up)");
  detect->require_subcommand(1);

  // detect spread
  {
    auto* cmd = detect->add_subcommand(
        "spread", "Classify a spread garment and find its openings in one recorded frame");
    struct Opts : DetectOpts {
      std::string input, out = "out/detect-spread";
      int frame = 0;
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("SEQUENCE", o->input, "Recorded sequence directory (hemline-sequence)")
        ->required();
    cmd->add_option("--frame", o->frame, "Frame index (default 0)");
    cmd->add_option("--out", o->out, "Output directory (JSON + figures)");
    add_detector_flags(cmd, *o);
    cmd->callback([o] {
      const io::SequenceReader seq(o->input);
      require(o->frame >= 0 && static_cast<std::size_t>(o->frame) < seq.size(), o->input,
              ": frame ", o->frame, " out of range (", seq.size(), " frames)");
      const Frame f = seq.frame(o->frame);
      const detect::SpreadDetectorOptions opts = detector_options(*o);
      const detect::SpreadDetection d = detect::detect_spread(f, opts);
      fs::create_directories(o->out);
      io::write_file_atomic(fs::path(o->out) / "detection.json", detect::to_json(d) + "\n");
      detect::write_spread_figures(o->out, f, d, opts.templates);
      std::cout << "status " << detect::to_string(d.status)
                << (d.message.empty() ? "" : " (" + d.message + ")") << "\n";
      for (const auto& [name, m] : d.scores) std::cout << "  m(" << name << ") = " << m << "\n";
      if (d.status == detect::SpreadStatus::Ok) {
        std::cout << "category " << d.category << ", " << d.openings.size() << " openings:\n";
        for (const auto& op : d.openings)
          std::cout << "  " << op.name << ": " << std::fixed << std::setprecision(3)
                    << (op.b - op.a).norm() << " m at (" << 0.5 * (op.a + op.b).transpose()
                    << ")\n";
      }
      std::cout << "time " << d.total_ms << " ms; wrote " << o->out
                << "/{detection.json,segmentation.png,openings.png,matching.svg,turning.svg}\n";
    });
  }

  // detect held
  {
    auto* cmd = detect->add_subcommand(
        "held",
        "The opening of a garment held up before the camera (thesis 4.3.2) in one or several "
        "frames, and the other hand's boundary grasp (4.3.3)");
    struct Opts {
      std::string input, out = "out/detect-held";
      int frame = 0, frames = 1;
      double length = 0;
      std::vector<int> roi;
      int average = 1;
      HeldDetectorFlags detector;
      double agreement = 0.02;
      int consensus = 3;
      std::string hand;
      std::vector<double> robot_point{-0.62, 0.0, 0.32};
    };
    auto o = std::make_shared<Opts>();
    cmd->add_option("SEQUENCE", o->input, "Recorded sequence directory (hemline-sequence)")
        ->required();
    cmd->add_option("--frame", o->frame, "Frame index (default 0): the last frame detected on");
    cmd->add_option("--frames", o->frames,
                    "Detect on this many consecutive frames ending at --frame (default 1); the "
                    "answer is the frame most of them agree with when --consensus do, else the "
                    "latest with an opening");
    cmd->add_option("--agreement", o->agreement,
                    "Two frames' cycles agree when the larger mean distance between their 1 cm "
                    "points is at most this (m; default 0.02)");
    cmd->add_option("--consensus", o->consensus,
                    "Frames (the answer included) that must agree for the consensus to outvote "
                    "the latest frame (default 3)");
    cmd->add_option("--length", o->length, "Expected opening circumference (m; 0 = any)");
    cmd->add_option("--roi", o->roi, "Region of interest u0 v0 u1 v1 (pixels)")->expected(4);
    cmd->add_option("--average", o->average,
                    "Each detection on the motion-aware mean depth of this many frames ending at "
                    "it");
    const detect::HeldOptions defaults;
    o->detector.add(cmd, &defaults);
    cmd->add_option("--hand", o->hand,
                    "Plan the boundary grasp (4.3.3) for this hand (left or right) over the frames "
                    "that agree with the answer; default: no grasp")
        ->check(CLI::IsMember({"left", "right"}));
    cmd->add_option("--robot-point", o->robot_point,
                    "Where the robot looks from, for the grasp's clockwise order (world, m; "
                    "default -0.62 0 0.32: the workcell's robot base at the held trial's hold "
                    "height)")
        ->expected(3);
    cmd->add_option("--out", o->out, "Output directory (JSON + pictures)");
    cmd->callback([o] {
      const io::SequenceReader seq(o->input);
      require(o->frame >= 0 && static_cast<std::size_t>(o->frame) < seq.size(), o->input,
              ": frame ", o->frame, " out of range (", seq.size(), " frames)");
      require(o->frames >= 1, "--frames ", o->frames, " must be >= 1");
      require(o->average >= 1, "--average ", o->average, " must be >= 1");
      require(o->frame - o->frames - o->average + 2 >= 0, "--frames ", o->frames, " and --average ",
              o->average, " need frames from ", o->frame - o->frames - o->average + 2,
              " on; the sequence starts at 0 (frames + average - 1 must be <= frame + 1 = ",
              o->frame + 1, ")");
      require(o->consensus >= 1, "--consensus ", o->consensus, " must be >= 1");
      require(std::isfinite(o->agreement) && o->agreement > 0, "--agreement ", o->agreement,
              " must be > 0");
      detect::HeldOptions opts;
      opts.expected_length_m = o->length;
      o->detector.apply(opts);
      if (!o->roi.empty()) opts.roi = PixelBox{o->roi[0], o->roi[1], o->roi[2], o->roi[3]};
      opts.validate("hemline detect held");
      // The look (detect::look): each frame's detection on the mean of the --average frames
      // ending at it, the answer, and the boundary grasp over the frames that agree with it.
      std::vector<detect::LookView> views;
      std::vector<Frame> frames;  // the detection frames
      const int first = o->frame - o->frames + 1;
      for (int k = first - o->average + 1; k <= o->frame; ++k) {
        Frame f = seq.frame(k);
        require(f.depth.size() == f.cloud.size() && f.depth.size() > 0, o->input, ": frame ", k,
                " has no depth image");
        views.push_back({f.depth, f.camera, std::nullopt, std::nullopt, {}});
        if (k >= first) frames.push_back(std::move(f));
      }
      const detect::LookOptions lo{o->average, o->agreement, o->consensus};
      std::optional<detect::BoundaryGraspPlanner> planner;
      if (!o->hand.empty()) {
        const Eigen::Vector3d robot(o->robot_point[0], o->robot_point[1], o->robot_point[2]);
        planner.emplace(robot::parse_hand(o->hand), robot,
                        frames.back().camera.X_world_camera().translation());
      }
      const detect::Look look = detect::look(views, opts, lo, planner ? &*planner : nullptr);
      const std::size_t answer = static_cast<std::size_t>(look.answer);
      const Frame& answer_frame = frames[answer];
      const detect::HeldDetection& answer_det = look.frames[answer].detection;
      const std::optional<detect::BoundaryGrasp>& grasp = look.grasp;
      const fs::path dir = o->out;
      fs::create_directories(dir);
      // Figs. 4.11 / 4.14: edges, thinned edges, the selected cycle and the grasp over the colour.
      detect::write_held_figure(dir / "steps.png", answer_frame, answer_det, {},
                                grasp && grasp->found ? &*grasp : nullptr);
      io::write_file_atomic(dir / "detection.json", detect::to_json(answer_det) + "\n");
      json frames_json = json::array();
      for (std::size_t i = 0; i < look.frames.size(); ++i) {
        const detect::HeldDetection& h = look.frames[i].detection;
        frames_json.push_back({{"frame", first + static_cast<int>(i)},
                               {"status", detect::to_string(h.status)},
                               {"length_m", h.length_m},
                               {"convex_ratio", h.convex_ratio},
                               {"total_ms", h.total_ms}});
      }
      json look_json = {{"frames", frames_json},
                        {"answer_frame", first + look.answer},
                        {"support", look.agreeing.size()},
                        {"agreement_m", o->agreement},
                        {"consensus", o->consensus}};
      if (grasp) look_json["grasp"] = json::parse(detect::to_json(*grasp));
      io::write_file_atomic(dir / "look.json", look_json.dump(1) + "\n");
      std::cout << "status " << detect::to_string(answer_det.status)
                << (answer_det.message.empty() ? "" : " (" + answer_det.message + ")") << "; frame "
                << first + look.answer << " (" << look.found << " of " << look.frames.size()
                << " frames found an opening, " << look.agreeing.size() << " agree); "
                << answer_det.cycles << " cycles"
                << (answer_det.search_complete ? "" : " (limit reached)") << "; time "
                << answer_det.total_ms << " ms";
      if (!o->hand.empty())
        std::cout << "; grasp " << (grasp && grasp->found ? "found" : "none")
                  << (grasp && !grasp->found && !grasp->message.empty()
                          ? " (" + grasp->message + ")"
                          : "");
      std::cout << "; wrote " << o->out << "/{detection.json,look.json,steps.png}\n";
    });
  }

  // detect study
  {
    auto* cmd = detect->add_subcommand(
        "study", "The simulated spread-garment test set: accuracy in the format of Table 4.2");
    struct Opts : DetectOpts {
      std::string out = "out/detect-study";
      task::SpreadStudyOptions study;
      std::string shard;
    };
    auto o = std::make_shared<Opts>();
    o->table = "z";
    cmd->add_option("--out", o->out, "Output directory");
    cmd->add_option("--deformed", o->study.drop_m,
                    "Drop each garment from this height (m) and let it settle (deformed set)");
    cmd->add_option("--settle", o->study.settle_s, "Settling time after the drop (s)");
    cmd->add_flag("--resume", o->study.run.resume,
                  "Keep the scenes already in OUT/trials.jsonl (same settings)");
    cmd->add_option("--threads", o->study.run.threads, "Scenes run in parallel (default 2)");
    cmd->add_option("--shard", o->shard, "Run only shard K of N of the scenes, e.g. 2/3");
    cmd->add_option("--figures", o->study.figures,
                    "Figures for the first N scenes of each category and table, and for every "
                    "misclassified one (0 = none)");
    add_detector_flags(cmd, *o);
    cmd->callback([o] {
      task::SpreadStudyOptions so = o->study;
      so.detector = detector_options(*o);
      if (!o->shard.empty()) so.run.shard = task::Shard::parse(o->shard);
      const fs::path dir = o->out;
      fs::create_directories(dir);
      so.run.dir = dir;
      so.run.progress = progress_printer("scene", [](const json& j) {
        return j["id"].get<std::string>() + ": " + j["status"].get<std::string>() + " " +
               j["detected"].get<std::string>() + (j["correct"].get<bool>() ? "" : "  <-- WRONG");
      });
      const task::StudyRun run = task::run_spread_study(so);
      const int errors = report_spread(dir, run);
      require(errors == 0, errors, " scenes failed with an error (see ERROR above and ",
              (dir / "trials.jsonl").string(), ")");
    });
  }
}

int report_spread(const fs::path& dir, const task::StudyRun& run) {
  const task::SpreadSummary summary = task::summarize_spread(run);
  const std::string md = task::to_markdown(summary);
  io::write_file_atomic(dir / "results.json", task::to_json(summary, run));
  io::write_file_atomic(dir / "table.md", md);
  std::cout << "\n"
            << md << "\nwrote " << (dir / "results.json").string() << ", "
            << (dir / "table.md").string() << "\n";
  return summary.errors;
}

}  // namespace hemline::cli
