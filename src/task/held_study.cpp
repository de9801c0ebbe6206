#include "hemline/task/held_study.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <mutex>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/detect/figures.hpp"

namespace hemline::task {
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

const json& at(const json& j, const char* key, const std::string& path) {
  require(j.is_object() && j.contains(key), "held trial record: no '", path, key, "'");
  return j[key];
}

}  // namespace

HeldOutcome held_outcome(const std::string& text) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    fail("held trial record: not JSON (", e.what(), ")");
  }
  HeldOutcome o;
  try {
    o.success = at(j, "success", "").get<bool>();
    const json& i = at(j, "initial", "");
    const json& d = at(j, "detection", "");
    const json& b = at(j, "boundary", "");
    o.initial_ok = at(i, "ok", "initial.").get<bool>();
    o.initial_failure = at(i, "failure", "initial.").get<std::string>();
    o.v1_towards_opening = at(i, "v1_towards_opening", "initial.").get<bool>();
    o.detection_ok = at(d, "ok", "detection.").get<bool>();
    o.detection_failure = at(d, "failure", "detection.").get<std::string>();
    o.rim_error_m = at(d, "rim_error_m", "detection.").get<double>();
    o.detect_ms = at(d, "detect_ms", "detection.").get<double>();
    o.boundary_ok = at(b, "ok", "boundary.").get<bool>();
    o.boundary_failure = at(b, "failure", "boundary.").get<std::string>();
  } catch (const json::type_error& e) {
    fail("held trial record: a value of the wrong type (", e.what(), ")");
  }
  return o;
}

HeldSummary summarize_held(const std::string& garment, const StudyRun& run) {
  HeldSummary s;
  s.garment = garment;
  s.trials = static_cast<int>(run.trials.size());
  std::vector<double> err, ms;
  for (const TrialRecord& r : run.trials) {
    if (!r.ok()) {
      ++s.errors;
      ++s.failures["error"];
      continue;
    }
    const HeldOutcome o = held_outcome(r.result);
    s.v1_towards_opening += o.v1_towards_opening;
    if (!o.initial_ok) {
      ++s.failures["initial: " + o.initial_failure];
      continue;
    }
    ++s.initial_ok;
    ++s.detection_attempted;
    ms.push_back(o.detect_ms);
    if (!o.detection_ok) {
      ++s.failures["detection: " + o.detection_failure];
      continue;
    }
    ++s.detection_ok;
    err.push_back(1000 * o.rim_error_m);
    ++s.boundary_attempted;
    if (!o.boundary_ok) {
      ++s.failures["boundary: " + o.boundary_failure];
      continue;
    }
    ++s.boundary_ok;
    s.overall += o.success;
  }
  s.rim_error_mm_median = median(err);
  s.detect_ms_median = median(ms);
  return s;
}

StudyRun run_held_study(const HeldTrialSettings& st, const HeldStudyOptions& o) {
  require(o.trials > 0, "run_held_study: trials = ", o.trials, " must be > 0");
  require(o.figures >= 0, "run_held_study: figures = ", o.figures, " must be >= 0");
  st.validate();
  Study study;
  study.name = std::string("held ") + sim::to_string(st.kind);
  study.settings = to_json(st);
  for (int k = 0; k < o.trials; ++k) study.seeds.push_back(o.seed + static_cast<std::uint64_t>(k));
  const fs::path figures = o.run.dir.empty() ? fs::path() : o.run.dir / "figures";
  std::mutex mu;
  std::vector<std::string> warnings;
  study.run = [&](int k, std::uint64_t seed) {
    const HeldTrial t = run_held_trial(st, seed, !figures.empty());
    json r = json::parse(to_json(t));
    r["trial"] = k;
    // A picture that cannot be written is reported, the trial's result kept.
    if (!figures.empty()) {
      try {
        const std::string name = std::to_string(k);
        if (t.initial_capture && (k < o.figures || (o.figures > 0 && !t.v1_towards_opening))) {
          fs::create_directories(figures);
          detect::write_initial_grasp_figure(figures / (name + "_initial.png"), *t.initial_capture,
                                             t.initial);
        }
        if (t.capture && t.detection &&
            (k < o.figures || (o.figures > 0 && t.initial_ok && !t.detected))) {
          fs::create_directories(figures);
          detect::write_held_figure(figures / (name + ".png"), *t.capture, *t.detection,
                                    t.truth_rim, &t.boundary);
        }
      } catch (const std::exception& e) {
        std::lock_guard lock(mu);
        warnings.push_back(to_message("trial ", k, ": ", e.what()));
      }
    }
    return r.dump();
  };
  study.check_kept = [](const std::string& result) { held_outcome(result); };
  StudyRun run = run_study(study, o.run);
  run.warnings = std::move(warnings);
  return run;
}

std::string share_text(int a, int b) {
  std::ostringstream o;
  o << a << "/" << b << " (" << std::fixed << std::setprecision(1) << (b ? 100.0 * a / b : 0.0)
    << " %)";
  return o.str();
}

std::string to_json(const std::vector<HeldSummary>& all) {
  json out = json::object();
  for (const HeldSummary& s : all) {
    const int n = s.trials - s.errors;
    json f = json::object();
    for (const auto& [k, c] : s.failures) f[k] = c;
    out[s.garment] = {{"trials", s.trials},
                      {"errors", s.errors},
                      {"initial_grasp", {s.initial_ok, n}},
                      {"detection", {s.detection_ok, s.detection_attempted}},
                      {"boundary_grasp", {s.boundary_ok, s.boundary_attempted}},
                      {"overall", {s.overall, n}},
                      {"v1_towards_opening", {s.v1_towards_opening, n}},
                      {"rim_error_mm_median", s.rim_error_mm_median},
                      {"detect_ms_median", s.detect_ms_median},
                      {"failures", f}};
  }
  return out.dump(1) + "\n";
}

std::string to_markdown(const std::vector<HeldSummary>& all) {
  std::ostringstream md;
  md << "| garment | initial grasp | detection | boundary grasp | overall | v1 to opening | "
        "rim error mm (median) | failures |\n|---|---|---|---|---|---|---|---|\n";
  for (const HeldSummary& s : all) {
    const int n = s.trials - s.errors;
    std::ostringstream fs_;
    for (const auto& [k, c] : s.failures) fs_ << (fs_.tellp() > 0 ? "; " : "") << k << " " << c;
    md << "| " << s.garment << " | " << share_text(s.initial_ok, n) << " | "
       << share_text(s.detection_ok, s.detection_attempted) << " | "
       << share_text(s.boundary_ok, s.boundary_attempted) << " | " << share_text(s.overall, n)
       << " | " << share_text(s.v1_towards_opening, n) << " | " << std::fixed
       << std::setprecision(1) << s.rim_error_mm_median << " | " << fs_.str() << " |\n";
  }
  md << "\nThesis (real robot, knit cap, 12 trials): initial grasp 11/12 (91.7 %), detection "
        "10/11 (90.9 %), boundary grasp 8/10 (80.0 %), overall 66.7 %.\n";
  return md.str();
}

}  // namespace hemline::task
