// hemline task held: the interactive detection and grasping experiment (thesis 4.3.4, Table 4.3)
// in the simulated workcell, N random trials per garment, resumable, with per-stage success and
// failure classes.
#include <atomic>
#include <chrono>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <thread>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/detect/figures.hpp"
#include "hemline/task/held_trial.hpp"

namespace hemline::cli {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string pct(int a, int b) {
  std::ostringstream o;
  o << a << "/" << b << " (" << std::fixed << std::setprecision(1) << (b ? 100.0 * a / b : 0.0)
    << " %)";
  return o.str();
}

// The first key path at which two JSON values differ ("" if equal).
std::string first_difference(const json& a, const json& b, const std::string& at = "") {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      const std::string p = at.empty() ? k : at + "." + k;
      if (!b.contains(k)) return p;
      if (std::string d = first_difference(v, b[k], p); !d.empty()) return d;
    }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k)) return at.empty() ? k : at + "." + k;
    return "";
  }
  return a == b ? "" : (at.empty() ? "(the whole value)" : at);
}

}  // namespace

void add_task(CLI::App& app) {
  auto* task = app.add_subcommand("task", "Whole tasks in the simulated workcell");
  task->require_subcommand(1);
  auto* cmd = task->add_subcommand(
      "held", "Pick a dropped garment up, detect its opening, grasp around it (Table 4.3)");
  struct Opts {
    std::vector<std::string> garments{"knit_cap"};
    int trials = 50;
    std::uint64_t seed = 1;
    std::string out = "out/task-held";
    bool resume = false;
    int figures = 3;
    int threads = 2;
    double spacing = 0.015;
    double drop = 0.3;
    double turn = 30;
    double cam_elevation = 45, cam_distance = 1.1, cam_azimuth = 0;
    int average = 4;
    HeldDetectorFlags detector;
    std::vector<double> hold;
    double reach = 0.03;
    std::optional<double> finger_span;
    bool no_reach_check = false;
    bool straight_approach = false;
    std::optional<int> retries;
    std::optional<double> retry_turn;
    std::optional<double> retry_shake;
    std::optional<int> look_min_frames;
    std::optional<int> consensus_frames;
    std::optional<double> look_agreement;
    std::optional<std::string> cloth_contact;
    std::string layer;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--garment", o->garments,
                  "Garment kinds (knit_cap, stocking, leg_warmer, pants, sweater, glove)");
  cmd->add_option("--trials", o->trials, "Trials per garment");
  cmd->add_option("--seed", o->seed, "Seed of trial 0 (trial k: seed + k)");
  cmd->add_option("--out", o->out, "Output directory");
  cmd->add_flag("--resume", o->resume, "Keep trials already in OUT/<garment>/trials");
  cmd->add_option("--figures", o->figures,
                  "Detection pictures for the first N trials and every detection failure");
  cmd->add_option("--threads", o->threads, "Trials run in parallel");
  cmd->add_option("--spacing", o->spacing, "Particle spacing (m)");
  cmd->add_option("--drop", o->drop, "Drop height (m)");
  cmd->add_option("--turn", o->turn, "Opening turned this far from the camera to the free hand");
  o->detector.add(cmd, nullptr);
  cmd->add_option("--grasp-layer", o->layer,
                  "What a closing hand takes: 'touched' (the layer its pinch touches) or 'all' "
                  "(every particle within --reach); default: the trial's setting")
      ->check(CLI::IsMember({"touched", "all"}));
  cmd->add_option("--average", o->average, "Depth frames averaged for each detection");
  cmd->add_option("--reach", o->reach, "Simulated hands catch cloth within this of the pinch (m)");
  cmd->add_option("--finger-span", o->finger_span,
                  "... of the segment from the fingertips this far back towards the palm (m; "
                  "default: the trial's 0.07; 0 = the fingertips alone)");
  cmd->add_option("--retries", o->retries,
                  "Looks again from a hold turned by ±45°, ±90°, … while no frame found an "
                  "opening, up to this many times (0 = one look, the thesis's protocol; default: "
                  "the trial's 4)");
  cmd->add_option("--retry-turn", o->retry_turn,
                  "... the hold turned by this many degrees about the vertical at each look (its "
                  "multiples in turn; default: the trial's 45)");
  cmd->add_option("--retry-shake", o->retry_shake,
                  "... after a lift of the garment by this many metres and back, fast (0.25 s "
                  "each way; default: the trial's 0.1; 0 = no shake)");
  cmd->add_option("--consensus-frames", o->consensus_frames,
                  "A look's answer is the frame most of its frames agree with when this many do "
                  "(itself included), else its latest frame with an opening (default: the "
                  "trial's 3; 1 = always the consensus, 5 = always the latest)");
  cmd->add_option("--look-frames", o->look_min_frames,
                  "A look is taken when this many of its frames agree with its answer (else the "
                  "robot looks again while --retries last; default: the trial's 1)");
  cmd->add_option("--look-agreement", o->look_agreement,
                  "... agree: the larger mean distance between their 1 cm points is at most this "
                  "(m; default: the trial's 0.02)");
  cmd->add_flag("--straight-approach", o->straight_approach,
                "Boundary grasp: the free hand goes to the stand-off on a straight line (default: "
                "a joint-space move; the last 10 cm are straight either way)");
  cmd->add_flag("--no-reach-check", o->no_reach_check,
                "Boundary grasp: the lowest-E segment even if the arm cannot reach it (the "
                "thesis's rule; default: the lowest-E reachable one)");
  cmd->add_option("--cloth-contact", o->cloth_contact,
                  "Regex of the robot's collision primitives that push the cloth, e.g. "
                  "'^[lr]h_(rf|lf)_' (ring and little fingers); '' = none; default: the trial's");
  cmd->add_option("--hold", o->hold, "Post-grasp hand position x y z (m; y mirrored for the right)")
      ->expected(3);
  cmd->add_option("--camera", o->cam_azimuth,
                  "Camera azimuth (deg; 0 = across the table, facing the robot)");
  cmd->add_option("--camera-elevation", o->cam_elevation, "Camera elevation (deg)");
  cmd->add_option("--camera-distance", o->cam_distance, "Camera distance from its target (m)");
  cmd->callback([o] {
    require(o->trials > 0, "--trials must be > 0");
    require(o->threads > 0, "--threads must be > 0");
    json summary = json::object();
    std::ostringstream md;
    md << "| garment | initial grasp | detection | boundary grasp | overall | v1 to opening | "
          "rim error mm (median) | failures |\n|---|---|---|---|---|---|---|---|\n";
    for (const std::string& gname : o->garments) {
      task::HeldTrialSettings st = task::held_trial_settings(sim::garment_kind(gname));
      st.spacing = o->spacing;
      st.drop_height = o->drop;
      st.face_turn_deg = o->turn;
      st.camera_azimuth_deg = o->cam_azimuth;
      st.average_frames = o->average;
      st.grasp_reach_m = o->reach;
      if (o->finger_span) st.finger_span_m = *o->finger_span;
      if (o->no_reach_check) st.boundary_reach_check = false;
      if (o->straight_approach) st.free_approach = false;
      if (o->retries) st.detect_retries = *o->retries;
      if (o->retry_turn) st.retry_turn_deg = *o->retry_turn;
      if (o->retry_shake) st.retry_shake_m = *o->retry_shake;
      if (o->look_min_frames) st.look_min_frames = *o->look_min_frames;
      if (o->consensus_frames) st.consensus_frames = *o->consensus_frames;
      if (o->look_agreement) st.look_agreement_m = *o->look_agreement;
      if (o->cloth_contact) st.cloth_contact = *o->cloth_contact;
      if (!o->layer.empty()) st.grasp_touched_layer = o->layer == "touched";
      o->detector.apply(st.held);
      if (!o->hold.empty()) st.hold_position = {o->hold[0], o->hold[1], o->hold[2]};
      st.camera_elevation_deg = o->cam_elevation;
      st.camera_distance_m = o->cam_distance;
      st.validate();
      const fs::path dir = fs::path(o->out) / gname;
      fs::create_directories(dir / "trials");
      // The settings go next to the trials; --resume keeps only trials made with the same
      // settings and seeds (else an error naming the first difference).
      const json settings = json::parse(task::to_json(st));
      const fs::path settings_file = dir / "settings.json";
      std::vector<std::optional<json>> kept(static_cast<std::size_t>(o->trials));
      if (o->resume) {
        for (int k = 0; k < o->trials; ++k) {
          const fs::path file = dir / "trials" / (std::to_string(k) + ".json");
          if (!fs::exists(file)) continue;
          json r = read_json_file(file);
          const std::uint64_t want = o->seed + static_cast<std::uint64_t>(k);
          require(r.is_object() && r.contains("seed") && r["seed"].is_number_unsigned() &&
                      r["seed"].get<std::uint64_t>() == want,
                  file.string(), ": not trial ", k, " of seed ", o->seed, " (its seed is ",
                  r.is_object() && r.contains("seed") ? r["seed"].dump() : std::string("missing"),
                  ", want ", want, "); resume with its --seed or leave out --resume");
          kept[static_cast<std::size_t>(k)] = std::move(r);
        }
        const bool any =
            std::any_of(kept.begin(), kept.end(), [](const auto& r) { return r.has_value(); });
        if (any) {
          require(fs::exists(settings_file), settings_file.string(),
                  ": missing, so the kept trials' settings are unknown (a run of an older "
                  "hemline?); leave out --resume to run them again");
          const std::string d = first_difference(read_json_file(settings_file), settings);
          require(d.empty(), settings_file.string(), ": the kept trials were run with another '", d,
                  "' than this run's; give the same options or leave out --resume");
        }
      }
      if (!o->resume)  // a new run: no trial of an earlier one is left to be taken for its
        for (const auto& e : fs::directory_iterator(dir / "trials"))
          if (e.path().extension() == ".json") fs::remove(e.path());
      std::ofstream(settings_file) << settings.dump(1) << "\n";
      std::vector<json> res(static_cast<std::size_t>(o->trials));
      std::mutex mu;
      std::atomic<int> next{0}, done{0};
      const auto t0 = std::chrono::steady_clock::now();
      auto worker = [&] {
        for (int k; (k = next++) < o->trials;) {
          const fs::path file = dir / "trials" / (std::to_string(k) + ".json");
          json r;
          bool resumed = false;
          if (kept[static_cast<std::size_t>(k)]) {
            r = std::move(*kept[static_cast<std::size_t>(k)]);
            resumed = true;
          } else {
            const task::HeldTrial t =
                task::run_held_trial(st, o->seed + static_cast<std::uint64_t>(k), true);
            r = json::parse(task::to_json(t));
            r["trial"] = k;
            if (t.initial_capture && (k < o->figures || !t.v1_towards_opening))
              detect::write_initial_grasp_figure(
                  dir / "figures" / (std::to_string(k) + "_initial.png"), t.initial_capture->frame,
                  t.initial);
            if (t.capture && t.detection && (k < o->figures || (t.initial_ok && !t.detected)))
              detect::write_held_figure(dir / "figures" / (std::to_string(k) + ".png"),
                                        t.capture->frame, *t.detection, t.truth_rim, &t.boundary);
            std::ofstream(file) << r.dump(1) << "\n";
          }
          std::lock_guard<std::mutex> lock(mu);
          res[static_cast<std::size_t>(k)] = r;
          const double el =
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
          const int d = ++done;
          auto stage = [&](const char* s) {
            const json& x = r[s];
            return x["ok"].get<bool>()                       ? std::string("ok")
                   : x["failure"].get<std::string>().empty() ? std::string("-")
                                                             : x["failure"].get<std::string>();
          };
          std::cout << "[" << gname << " " << d << "/" << o->trials << "] trial " << k
                    << (resumed ? " (kept)" : "") << ": initial " << stage("initial")
                    << ", detection " << stage("detection") << ", boundary " << stage("boundary")
                    << "   " << std::fixed << std::setprecision(0) << el << " s\n"
                    << std::flush;
        }
      };
      std::vector<std::thread> pool;
      for (int i = 0; i < std::min(o->threads, o->trials); ++i) pool.emplace_back(worker);
      for (auto& th : pool) th.join();

      int ig = 0, det = 0, bg = 0, ok = 0, v1 = 0, attempted_det = 0, attempted_bg = 0;
      std::map<std::string, int> failures;
      std::vector<double> err, ms;
      for (const auto& r : res) {
        v1 += r["initial"]["v1_towards_opening"].get<bool>();
        if (!r["initial"]["ok"].get<bool>()) {
          ++failures["initial: " + r["initial"]["failure"].get<std::string>()];
          continue;
        }
        ++ig;
        ++attempted_det;
        ms.push_back(r["detection"]["detect_ms"].get<double>());
        if (!r["detection"]["ok"].get<bool>()) {
          ++failures["detection: " + r["detection"]["failure"].get<std::string>()];
          continue;
        }
        ++det;
        err.push_back(1000 * r["detection"]["rim_error_m"].get<double>());
        ++attempted_bg;
        if (!r["boundary"]["ok"].get<bool>()) {
          ++failures["boundary: " + r["boundary"]["failure"].get<std::string>()];
          continue;
        }
        ++bg;
        ok += r["success"].get<bool>();
      }
      json f = json::object();
      std::ostringstream fs_;
      for (const auto& [k, n] : failures) {
        f[k] = n;
        fs_ << (fs_.tellp() > 0 ? "; " : "") << k << " " << n;
      }
      summary[gname] = {{"trials", o->trials},
                        {"initial_grasp", {ig, o->trials}},
                        {"detection", {det, attempted_det}},
                        {"boundary_grasp", {bg, attempted_bg}},
                        {"overall", {ok, o->trials}},
                        {"v1_towards_opening", {v1, o->trials}},
                        {"rim_error_mm_median", median(err)},
                        {"detect_ms_median", median(ms)},
                        {"failures", f}};
      md << "| " << gname << " | " << pct(ig, o->trials) << " | " << pct(det, attempted_det)
         << " | " << pct(bg, attempted_bg) << " | " << pct(ok, o->trials) << " | "
         << pct(v1, o->trials) << " | " << std::fixed << std::setprecision(1) << median(err)
         << " | " << fs_.str() << " |\n";
      std::cout << gname << ": initial " << pct(ig, o->trials) << ", detection "
                << pct(det, attempted_det) << ", boundary " << pct(bg, attempted_bg) << ", overall "
                << pct(ok, o->trials) << "\n";
    }
    md << "\nThesis (real robot, knit cap, 12 trials): initial grasp 11/12 (91.7 %), detection "
          "10/11 (90.9 %), boundary grasp 8/10 (80.0 %), overall 66.7 %.\n";
    std::ofstream(fs::path(o->out) / "results.json") << summary.dump(1) << "\n";
    std::ofstream(fs::path(o->out) / "table.md") << md.str();
    std::cout << md.str() << "wrote " << o->out << "/{results.json,table.md,<garment>/}\n";
  });
}

}  // namespace hemline::cli
