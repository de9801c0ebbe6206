// hemline task held: the interactive detection and grasping experiment (thesis 4.3.4, Table 4.3)
// in the simulated workcell, N trials per garment (task::run_held_study), resumable, with
// per-stage success and failure classes.
#include <iomanip>
#include <iostream>
#include <optional>
#include <sstream>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/io/output.hpp"
#include "hemline/task/held_study.hpp"

namespace hemline::cli {
namespace fs = std::filesystem;

namespace {

template <class T>
std::string shown(const T& v) {
  std::ostringstream o;
  o << v;
  return " (default " + o.str() + ")";
}

}  // namespace

task::HeldSummary report_held_garment(const std::string& gname, const task::StudyRun& run) {
  const task::HeldSummary s = task::summarize_held(gname, run);
  std::cout << gname << ": initial " << task::share_text(s.initial_ok, s.trials - s.errors)
            << ", detection " << task::share_text(s.detection_ok, s.detection_attempted)
            << ", boundary " << task::share_text(s.boundary_ok, s.boundary_attempted)
            << ", overall " << task::share_text(s.overall, s.trials - s.errors)
            << (s.errors ? ", " + std::to_string(s.errors) + " trials failed with an error" : "")
            << "\n";
  return s;
}

void report_held(const fs::path& out, const std::vector<task::HeldSummary>& summaries) {
  const std::string md = task::to_markdown(summaries);
  io::write_file_atomic(out / "results.json", task::to_json(summaries));
  io::write_file_atomic(out / "table.md", md);
  std::cout << md << "wrote " << out.string() << "/{results.json,table.md,<garment>/}\n";
}

void add_task(CLI::App& app) {
  auto* task = app.add_subcommand("task", "Whole tasks in the simulated workcell");
  task->require_subcommand(1);
  auto* cmd = task->add_subcommand(
      "held", "Pick a dropped garment up, detect its opening, grasp around it (Table 4.3)");
  // Every default shown below is the knit cap's trial (task::HeldTrialSettings); another
  // garment's differences come from task::held_trial_settings(kind).
  const task::HeldTrialSettings d;
  struct Opts {
    std::vector<std::string> garments{"knit_cap"};
    task::HeldStudyOptions study;
    std::string out = "out/task-held";
    std::string shard;
    std::optional<double> spacing, drop, turn, cam_elevation, cam_distance, cam_azimuth, reach,
        finger_span, retry_turn, retry_shake, look_agreement;
    std::optional<int> average, retries, look_min_frames, consensus_frames;
    HeldDetectorFlags detector;
    std::vector<double> hold;
    bool no_reach_check = false;
    bool straight_approach = false;
    std::optional<std::string> cloth_contact;
    std::string layer;
    std::vector<std::string> set;
  };
  auto o = std::make_shared<Opts>();
  cmd->add_option("--garment", o->garments,
                  "Garment kinds (knit_cap, stocking, leg_warmer, pants, sweater, glove)");
  cmd->add_option("--trials", o->study.trials, "Trials per garment" + shown(o->study.trials));
  cmd->add_option("--seed", o->study.seed, "Seed of trial 0 (trial k: seed + k)");
  cmd->add_option("--out", o->out, "Output directory");
  cmd->add_flag("--resume", o->study.run.resume,
                "Keep the trials already in OUT/<garment>/trials.jsonl (same settings and seeds)");
  cmd->add_option("--shard", o->shard,
                  "Run only shard K of N (trials whose index is K-1 modulo N), e.g. 2/3");
  cmd->add_option("--figures", o->study.figures,
                  "Pictures of the first N trials and of every detection failure (0 = none)" +
                      shown(o->study.figures));
  cmd->add_option("--threads", o->study.run.threads,
                  "Trials run in parallel" + shown(o->study.run.threads));
  cmd->add_option("--spacing", o->spacing, "Particle spacing (m)" + shown(d.spacing));
  cmd->add_option("--drop", o->drop, "Drop height (m)" + shown(d.drop_height));
  cmd->add_option(
      "--turn", o->turn,
      "Opening turned this far from the camera to the free hand (deg)" + shown(d.face_turn_deg));
  o->detector.add(cmd, nullptr);
  cmd->add_option("--grasp-layer", o->layer,
                  "What a closing hand takes: 'touched' (the layer its pinch touches) or 'all' "
                  "(every particle within --reach)" +
                      shown(d.grasp_touched_layer ? "touched" : "all"))
      ->check(CLI::IsMember({"touched", "all"}));
  cmd->add_option("--average", o->average,
                  "Depth frames averaged for each detection" + shown(d.average_frames));
  cmd->add_option(
      "--reach", o->reach,
      "Simulated hands catch cloth within this of the pinch (m)" + shown(d.grasp_reach_m));
  cmd->add_option("--finger-span", o->finger_span,
                  "... of the segment from the fingertips this far back towards the palm (m; 0 = "
                  "the fingertips alone)" +
                      shown(d.finger_span_m));
  cmd->add_option("--retries", o->retries,
                  "Looks again from a hold turned by ±45°, ±90°, … while no frame found an "
                  "opening, up to this many times (0 = one look, the thesis's protocol)" +
                      shown(d.detect_retries));
  cmd->add_option("--retry-turn", o->retry_turn,
                  "... the hold turned by this many degrees about the vertical at each look (its "
                  "multiples in turn)" +
                      shown(d.retry_turn_deg));
  cmd->add_option("--retry-shake", o->retry_shake,
                  "... after a lift of the garment by this many metres and back, fast (0 = no "
                  "shake)" +
                      shown(d.retry_shake_m));
  cmd->add_option("--consensus-frames", o->consensus_frames,
                  "A look's answer is the frame most of its frames agree with when this many do "
                  "(itself included), else its latest frame with an opening (1 = always the "
                  "consensus, more than --average's frames = always the latest)" +
                      shown(d.consensus_frames));
  cmd->add_option("--look-frames", o->look_min_frames,
                  "A look is taken when this many of its frames agree with its answer (else the "
                  "robot looks again while --retries last)" +
                      shown(d.look_min_frames));
  cmd->add_option("--look-agreement", o->look_agreement,
                  "... agree: the larger mean distance between their 1 cm points is at most this "
                  "(m)" +
                      shown(d.look_agreement_m));
  cmd->add_flag("--straight-approach", o->straight_approach,
                "Boundary grasp: the free hand goes to the stand-off on a straight line (default: "
                "a joint-space move; the last 10 cm are straight either way)");
  cmd->add_flag("--no-reach-check", o->no_reach_check,
                "Boundary grasp: the lowest-E segment even if the arm cannot reach it (the "
                "thesis's rule; default: the lowest-E reachable one)");
  cmd->add_option("--cloth-contact", o->cloth_contact,
                  "Regex of the robot's collision primitives that push the cloth, e.g. "
                  "'^[lr]h_(rf|lf)_' (ring and little fingers); '' = none (default)");
  cmd->add_option("--hold", o->hold,
                  "Post-grasp hand position x y z (m; y mirrored for the right hand; default "
                  "the garment's)")
      ->expected(3);
  cmd->add_option(
      "--camera", o->cam_azimuth,
      "Camera azimuth (deg; 0 = across the table, facing the robot)" + shown(d.camera_azimuth_deg));
  cmd->add_option("--camera-elevation", o->cam_elevation,
                  "Camera elevation (deg)" + shown(d.camera_elevation_deg));
  cmd->add_option("--camera-distance", o->cam_distance,
                  "Camera distance from its target (m)" + shown(d.camera_distance_m));
  cmd->add_option("--set", o->set,
                  "Any trial setting by its name in OUT/<garment>/settings.json, as "
                  "KEY=JSON (nested keys with dots), e.g. --set held.min_facing=0.3 --set "
                  "'hold_position=[-0.1,0.06,0.35]'; applied after the other options");
  cmd->callback([o] {
    require(!o->garments.empty(), "--garment: give at least one garment");
    if (!o->shard.empty()) o->study.run.shard = task::Shard::parse(o->shard);
    std::vector<task::HeldSummary> summaries;
    int errors = 0, warnings = 0;
    fs::create_directories(o->out);
    for (const std::string& gname : o->garments) {
      task::HeldTrialSettings st = task::held_trial_settings(sim::garment_kind(gname));
      if (o->spacing) st.spacing = *o->spacing;
      if (o->drop) st.drop_height = *o->drop;
      if (o->turn) st.face_turn_deg = *o->turn;
      if (o->cam_azimuth) st.camera_azimuth_deg = *o->cam_azimuth;
      if (o->cam_elevation) st.camera_elevation_deg = *o->cam_elevation;
      if (o->cam_distance) st.camera_distance_m = *o->cam_distance;
      if (o->average) st.average_frames = *o->average;
      if (o->reach) st.grasp_reach_m = *o->reach;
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
      for (const std::string& kv : o->set) task::apply_json(st, set_option_json(kv), "--set " + kv);
      st.validate();
      task::HeldStudyOptions so = o->study;
      so.run.dir = fs::path(o->out) / gname;
      fs::create_directories(so.run.dir);
      so.run.progress = [&](const task::StudyProgress& p) {
        const task::TrialRecord& r = *p.last;
        std::cout << "[" << gname << " " << p.done << "/" << p.total << "] trial " << r.index
                  << (r.kept ? " (kept)" : "") << ": ";
        if (!r.ok()) {
          std::cout << "ERROR " << r.error;
        } else {
          const task::HeldOutcome h = task::held_outcome(r.result);
          auto stage = [](bool ok, const std::string& f) {
            return ok ? std::string("ok") : f.empty() ? std::string("-") : f;
          };
          std::cout << "initial " << stage(h.initial_ok, h.initial_failure) << ", detection "
                    << stage(h.detection_ok, h.detection_failure) << ", boundary "
                    << stage(h.boundary_ok, h.boundary_failure);
        }
        std::cout << "   " << task::format_duration(p.elapsed_s);
        if (p.eta_s >= 0 && p.done < p.total)
          std::cout << ", ~" << task::format_duration(p.eta_s) << " left";
        std::cout << "\n" << std::flush;
      };
      const task::StudyRun run = task::run_held_study(st, so);
      if (run.repaired_bytes > 0)
        std::cerr << "hemline: " << (so.run.dir / "trials.jsonl").string()
                  << ": cut off a torn last line (" << run.repaired_bytes
                  << " bytes) and ran that trial again\n";
      const task::HeldSummary s = report_held_garment(gname, run);
      errors += s.errors;
      for (const std::string& w : run.warnings)
        std::cerr << "hemline: " << gname << " " << w << "\n";
      warnings += static_cast<int>(run.warnings.size());
      summaries.push_back(s);
    }
    report_held(o->out, summaries);
    require(errors == 0, errors, " trials failed with an error (see ERROR above and ", o->out,
            "/<garment>/trials.jsonl); the summaries leave them out");
    require(warnings == 0, warnings,
            " pictures could not be written (see above); the trials' "
            "results are kept");
  });
}

}  // namespace hemline::cli
