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
#include "hemline/detect/spread.hpp"
#include "hemline/io/image_io.hpp"
#include "hemline/io/sequence.hpp"
#include "hemline/robot/robot.hpp"
#include "hemline/sim/spread_scenes.hpp"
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
  int band = 4;
  double scale = 0.5;
  double max_distance = 0.8;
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
  d.segmentation.band_px = o.band;
  d.segmentation.scale = o.scale;
  d.max_match_distance = o.max_distance;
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
  cmd->add_option("--band", o.band, "GrabCut band around the depth boundary (px; 0 = whole box)");
  cmd->add_option("--scale", o.scale,
                  "GrabCut image scale in (0, 1] (default 0.5; 1 = full resolution, ~5x slower)");
  cmd->add_flag("--edge-on-table", o.table_edge,
                "Intersect the outline's rays with the table itself (thesis) instead of the "
                "plane at the measured edge height");
  cmd->add_flag("--css-corners", o.css_only,
                "Polygon vertices at the CSS corner samples (thesis), without line-fit refinement");
  cmd->add_option("--max-distance", o.max_distance,
                  "Largest turning-function distance still classified");
}

std::vector<detect::NamedSegment> detected_segments(const detect::SpreadDetection& d) {
  std::vector<detect::NamedSegment> out;
  for (const auto& o : d.openings) out.push_back({o.name, o.a, o.b});
  return out;
}

struct Stat {
  std::vector<double> v;
  double mean() const {
    double s = 0;
    for (double x : v) s += x;
    return v.empty() ? NAN : s / v.size();
  }
  double sd() const {
    if (v.size() < 2) return NAN;
    const double m = mean();
    double s = 0;
    for (double x : v) s += (x - m) * (x - m);
    return std::sqrt(s / (v.size() - 1));
  }
};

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
      std::ofstream(fs::path(o->out) / "detection.json") << detect::to_json(d) << "\n";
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
      // Each frame's detection (on the mean of the --average frames ending at it).
      struct Detected {
        int frame;
        Frame f;
        detect::HeldDetection h;
      };
      std::vector<Detected> all;
      vision::DepthAverager avg(o->average);
      const int first = o->frame - o->frames + 1;
      for (int k = first - o->average + 1; k <= o->frame; ++k) {
        Frame f = seq.frame(k);
        require(f.depth.size() == f.cloud.size() && f.depth.size() > 0, o->input, ": frame ", k,
                " has no depth image");
        avg.add(f.depth);
        if (k < first) continue;
        detect::HeldDetection h = detect::detect_held(avg.mean(), f.camera, opts);
        all.push_back({k, std::move(f), std::move(h)});
      }
      // The answer: the consensus of the frames that found an opening, or the latest of them.
      std::vector<std::size_t> ok;
      std::vector<std::vector<Eigen::Vector3d>> loops;
      for (std::size_t i = 0; i < all.size(); ++i)
        if (all[i].h.status == detect::HeldStatus::Ok) {
          ok.push_back(i);
          loops.push_back(all[i].h.abcm_points);
        }
      std::size_t answer = all.size() - 1;
      std::vector<int> agreeing;  // indices into loops
      if (!ok.empty()) {
        const detect::LookAnswer a = detect::look_answer(loops, o->agreement, o->consensus);
        answer = ok[static_cast<std::size_t>(a.index)];
        agreeing = a.agreeing;
      }
      const Detected& d = all[answer];
      std::optional<detect::BoundaryGrasp> grasp;
      if (!o->hand.empty() && !agreeing.empty()) {
        const Eigen::Vector3d robot(o->robot_point[0], o->robot_point[1], o->robot_point[2]);
        detect::BoundaryGraspPlanner planner(robot::parse_hand(o->hand), robot,
                                             d.f.camera.X_world_camera().translation());
        for (int i : agreeing) grasp = planner.update(loops[static_cast<std::size_t>(i)]);
      }
      const fs::path dir = o->out;
      fs::create_directories(dir);
      // Figs. 4.11 / 4.14: edges, thinned edges, the selected cycle and the grasp over the colour.
      detect::write_held_figure(dir / "steps.png", d.f, d.h, {},
                                grasp && grasp->found ? &*grasp : nullptr);
      std::ofstream(dir / "detection.json") << detect::to_json(d.h) << "\n";
      json frames = json::array();
      for (const Detected& x : all)
        frames.push_back({{"frame", x.frame},
                          {"status", detect::to_string(x.h.status)},
                          {"length_m", x.h.length_m},
                          {"convex_ratio", x.h.convex_ratio},
                          {"total_ms", x.h.total_ms}});
      json look = {{"frames", frames},
                   {"answer_frame", d.frame},
                   {"support", agreeing.size()},
                   {"agreement_m", o->agreement},
                   {"consensus", o->consensus}};
      if (grasp) look["grasp"] = json::parse(detect::to_json(*grasp));
      std::ofstream(dir / "look.json") << look.dump(1) << "\n";
      std::cout << "status " << detect::to_string(d.h.status)
                << (d.h.message.empty() ? "" : " (" + d.h.message + ")") << "; frame " << d.frame
                << " (" << ok.size() << " of " << all.size() << " frames found an opening, "
                << agreeing.size() << " agree); " << d.h.cycles << " cycles"
                << (d.h.search_complete ? "" : " (limit reached)") << "; time " << d.h.total_ms
                << " ms";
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
      double drop = 0.0;
      double settle = 1.5;
      bool resume = false;
      int figures = 1;
    };
    auto o = std::make_shared<Opts>();
    o->table = "z";
    cmd->add_option("--out", o->out, "Output directory");
    cmd->add_option("--deformed", o->drop,
                    "Drop each garment from this height (m) and let it settle (deformed set)");
    cmd->add_option("--settle", o->settle, "Settling time after the drop (s)");
    cmd->add_flag("--resume", o->resume, "Keep scenes already in OUT/scenes");
    cmd->add_option("--figures", o->figures,
                    "Figures for the first N scenes of each category and table, and for every "
                    "misclassified one (0 = none)");
    add_detector_flags(cmd, *o);
    cmd->callback([o] {
      const auto scenes = sim::spread_test_set(o->drop);
      const detect::SpreadDetectorOptions opts = detector_options(*o);
      const fs::path dir = o->out;
      fs::create_directories(dir / "scenes");
      std::map<std::string, int> figures_done;
      json all = json::array();
      const auto t0 = std::chrono::steady_clock::now();
      for (std::size_t k = 0; k < scenes.size(); ++k) {
        const sim::SpreadScene& sc = scenes[k];
        const fs::path file = dir / "scenes" / (sc.id + ".json");
        json r;
        if (o->resume && fs::exists(file)) {
          r = read_json_file(file);
        } else {
          sim::Workcell w(sc.scene, k + 1);
          if (o->drop > 0) w.step(o->settle);
          sim::KinectCapture c;
          w.capture(1000 + k, c);
          const detect::SpreadDetection d = detect::detect_spread(c.frame, opts);
          std::vector<detect::NamedSegment> truth;
          for (const auto& t : sim::spread_truth(w)) truth.push_back({t.name, t.a, t.b});
          r["id"] = sc.id;
          r["category"] = sc.category;
          r["table"] = sc.table;
          r["status"] = detect::to_string(d.status);
          r["message"] = d.message;
          r["detected"] = d.category;
          r["correct"] = d.status == detect::SpreadStatus::Ok && d.category == sc.category;
          json sc_scores = json::object();
          for (const auto& [name, m] : d.scores) sc_scores[name] = m;
          r["scores"] = sc_scores;
          r["time_ms"] = d.total_ms;
          json errs = json::array();
          if (r["correct"].get<bool>())
            for (const auto& e : detect::segment_errors(detected_segments(d), truth))
              errs.push_back({{"detected", e.detected},
                              {"truth", e.truth},
                              {"position_mm", 1000 * e.position_m},
                              {"length_mm", 1000 * e.length_m},
                              {"length_signed_mm", 1000 * e.length_signed_m},
                              {"orientation_deg", e.orientation_deg}});
          r["errors"] = errs;
          const std::string key = sc.category + sc.table;
          if (figures_done[key] < o->figures || (o->figures > 0 && !r["correct"].get<bool>())) {
            ++figures_done[key];
            detect::write_spread_figures(dir / "figures" / sc.id, c.frame, d, opts.templates);
          }
          std::ofstream(file) << r.dump(1) << "\n";
        }
        all.push_back(r);
        std::cout << "[" << k + 1 << "/" << scenes.size() << "] " << sc.id << ": "
                  << r["status"].get<std::string>() << " " << r["detected"].get<std::string>()
                  << (r["correct"].get<bool>() ? "" : "  <-- WRONG") << "\n"
                  << std::flush;
      }
      // Table 4.2 (world frame) per table, plus classification accuracy.
      json summary;
      std::ostringstream md;
      md << "| error w.r.t. ground truth | black mean | black SD | multicoloured mean | "
            "multicoloured SD |\n|---|---|---|---|---|\n";
      std::map<std::string, std::map<std::string, Stat>> st;
      std::map<std::string, std::pair<int, int>> acc;
      std::map<std::string, Stat> times;
      for (const auto& r : all) {
        const std::string t = r["table"];
        acc[t].second++;
        acc[t].first += r["correct"].get<bool>();
        times[t].v.push_back(r["time_ms"].get<double>());
        for (const auto& e : r["errors"])
          for (const char* q : {"position_mm", "length_mm", "orientation_deg"})
            st[t][q].v.push_back(e[q].get<double>());
      }
      for (const char* q : {"position_mm", "length_mm", "orientation_deg"}) {
        md << "| " << q << " |";
        for (const char* t : {"black", "multicoloured"}) {
          md << " " << std::fixed << std::setprecision(1) << st[t][q].mean() << " | "
             << st[t][q].sd() << " |";
          summary[t][q] = {
              {"mean", st[t][q].mean()}, {"sd", st[t][q].sd()}, {"n", st[t][q].v.size()}};
        }
        md << "\n";
      }
      md << "| classified correctly |";
      for (const char* t : {"black", "multicoloured"}) {
        md << " " << acc[t].first << "/" << acc[t].second << " | |";
        summary[t]["correct"] = acc[t].first;
        summary[t]["scenes"] = acc[t].second;
        std::vector<double> tv = times[t].v;
        std::sort(tv.begin(), tv.end());
        summary[t]["median_time_ms"] = tv.empty() ? NAN : tv[tv.size() / 2];
      }
      md << "\n";
      std::ofstream(dir / "results.json")
          << json{{"summary", summary}, {"scenes", all}}.dump(1) << "\n";
      std::ofstream(dir / "table.md") << md.str();
      std::cout << "\n"
                << md.str() << "\nwrote " << (dir / "results.json").string() << ", "
                << (dir / "table.md").string() << " in "
                << std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count()
                << " s\n";
    });
  }
}

}  // namespace hemline::cli
