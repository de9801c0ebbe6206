// hemline policy study: the toy-problem hyperparameter study of thesis Figure 6.8 — six panels of
// "share of learning sessions solved after e episodes" (SVG + PNG each), curves.csv, sessions.csv
// (resumable), findings.json with the thesis's qualitative findings checked; and
// hemline policy toy: the toy problem of Figure 6.7 as a picture.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

#include "chart.hpp"
#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/io/output.hpp"
#include "hemline/policy/bspline.hpp"
#include "hemline/policy/study.hpp"
#include "hemline/task/policy_study.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kPi = std::numbers::pi;
void draw_panel(const std::string& panel, const std::vector<policy::VariantResult>& rows,
                const fs::path& stem) {
  const int limit = static_cast<int>(rows.front().solved_after.size()) - 1;
  Chart c(0, limit, 0, 1);
  c.w = 700;
  c.right = 196;  // legend
  c.img = cv::Mat(c.h, c.w, CV_8UC3, cv::Scalar(255, 255, 255));
  c.title = "Figure 6.8(" + panel + ")";
  c.xlabel = "episodes";
  c.ylabel = "share of sessions solved";
  c.axes(6, 5);
  int i = 0;
  for (const auto& r : rows) {
    std::vector<cv::Point2d> d;
    for (int e = 0; e <= limit; ++e) d.emplace_back(e, r.solved_after[e]);
    const std::string colour = kColours[i % 6];
    c.line(d, colour);
    const double ly = 0.95 - 0.08 * i;
    c.line({{limit * 1.03, ly}, {limit * 1.09, ly}}, colour);
    const auto p = c.at(limit * 1.11, ly);
    c.text(p.x, p.y + 4, r.variant.label, 11);
    ++i;
  }
  c.save(stem);
}

void draw_toy(const policy::ToyGeometry& g, const fs::path& stem) {
  Chart c(0, kPi, 0, kPi / 2);
  c.title = "Toy problem (Figure 6.7): success tube (green), early failure (red)";
  c.xlabel = "theta (rad), back pole 0 -> front pole pi";
  c.ylabel = "phi (rad)";
  std::vector<cv::Point2d> lo, hi, red_lo, red_hi;
  for (int i = 0; i <= 180; ++i) {
    const double t = kPi * i / 180, m = policy::toy_center(g, t);
    lo.emplace_back(t, m - g.half_width);
    hi.emplace_back(t, m + g.half_width);
    red_lo.emplace_back(t, 0);
    red_hi.emplace_back(t, m - g.half_width - g.gap);
  }
  c.band(red_lo, red_hi, "#d62728");
  c.band(lo, hi, "#2ca02c");
  c.axes(6, 4);
  // Example paths: success (the centre, N = 10 least squares would be overkill: sampled centre),
  // early failure (too low), failure at release (too high).
  auto path = [&](const std::vector<double>& ctrl, const std::string& colour) {
    const policy::UniformBSpline b(ctrl, 0, kPi);
    std::vector<cv::Point2d> d;
    for (int i = 0; i <= 180; ++i) d.emplace_back(kPi * i / 180, b(kPi * i / 180));
    c.line(d, colour);
  };
  std::vector<double> centre(30);
  for (int i = 0; i < 30; ++i) centre[i] = policy::toy_center(g, kPi * i / 29);
  path(centre, "#1f77b4");
  std::vector<double> low = centre, high(6, 1.35);
  for (auto& v : low) v = std::max(0.0, v - 2.5 * g.half_width);
  path(low, "#e377c2");
  path(high, "#ff7f0e");
  c.save(stem);
}

json finding_json(const policy::Finding& f) {
  return {{"panel", f.panel},
          {"claim", f.claim},
          {"measured", f.measured},
          {"verdict", policy::to_string(f.verdict)}};
}

/// The study's variants from its inputs (the CLI's --reading, --panels, --phi-init).
std::vector<policy::StudyVariant> study_variants(const json& in) {
  const auto panels = in.at("panels").get<std::vector<std::string>>();
  std::vector<policy::StudyVariant> variants;
  for (auto v : policy::figure_6_8_variants(
           policy::parse_study_reading(in.at("reading").get<std::string>()))) {
    if (!panels.empty() && std::find(panels.begin(), panels.end(), v.panel) == panels.end())
      continue;
    if (!in.at("phi_init").is_null()) v.settings.phi_init = in.at("phi_init").get<double>();
    variants.push_back(v);
  }
  require(!variants.empty(), "--panels: no panel among a-f");
  return variants;
}

policy::ToyGeometry study_geometry(const json& in) {
  policy::ToyGeometry g;
  g.half_width = in.at("half_width").get<double>();
  return g;
}

/// Figures, curves.csv, sessions.csv, study.json of the results; the findings printed.
void write_policy_outputs(const fs::path& dir, const json& inputs, int sessions,
                          const std::vector<policy::VariantResult>& results) {
  const policy::ToyGeometry geometry = study_geometry(inputs);
  io::write_file_atomic(dir / "sessions.csv", task::sessions_csv(results));
  std::ostringstream curves;
  curves << "panel,label,episodes,solved_share\n";
  json summary = json::array();
  for (const auto& r : results) {
    for (std::size_t e = 0; e < r.solved_after.size(); ++e)
      curves << r.variant.panel << ",\"" << r.variant.label << "\"," << e << ","
             << r.solved_after[e] << "\n";
    summary.push_back({{"panel", r.variant.panel},
                       {"label", r.variant.label},
                       {"key", r.variant.key()},
                       {"solved_share", r.solved_share},
                       {"median_episodes",
                        std::isnan(r.median_episodes) ? json(nullptr) : json(r.median_episodes)}});
  }
  for (const char* p : {"a", "b", "c", "d", "e", "f"}) {
    std::vector<policy::VariantResult> rows;
    for (const auto& r : results)
      if (r.variant.panel == p) rows.push_back(r);
    if (!rows.empty()) draw_panel(p, rows, dir / (std::string("figure_6_8_") + p));
  }
  draw_toy(geometry, dir / "figure_6_7_toy");
  std::vector<policy::Finding> findings;
  if (inputs.at("panels").empty()) findings = policy::check_findings(results);
  json fj = json::array();
  int holding = 0;
  for (const auto& f : findings) {
    fj.push_back(finding_json(f));
    holding += f.holds();
    std::cout << "(" << f.panel << ") " << std::left << std::setw(11)
              << (std::string(policy::to_string(f.verdict)) + ":") << f.claim << "\n      "
              << f.measured << "\n";
  }
  io::write_file_atomic(dir / "curves.csv", curves.str());
  io::write_file_atomic(dir / "study.json", json{{"sessions", sessions},
                                                 {"reading", inputs.at("reading")},
                                                 {"geometry", policy::to_text(geometry)},
                                                 {"variants", summary},
                                                 {"findings", fj}}
                                                    .dump(2) +
                                                "\n");
  std::cout << holding << "/" << findings.size() << " findings of thesis 6.3.2 hold; wrote "
            << "figure_6_8_{a..f}.{svg,png}, figure_6_7_toy.{svg,png}, curves.csv, "
               "sessions.csv, study.json to "
            << dir.string() << "\n";
}

}  // namespace

void add_policy_study(CLI::App& policy) {
  auto* study = policy.add_subcommand(
      "study", "Reproduce the toy-problem hyperparameter study of Figure 6.8 (resumable)");
  auto out = std::make_shared<std::string>("out/policy-study");
  auto opts = std::make_shared<task::PolicyStudyOptions>();
  auto shard = std::make_shared<std::string>();
  study->add_option("--out", *out, "Output directory (default out/policy-study)");
  study->add_option("--sessions", opts->sessions,
                    "Sessions per variant (default " + std::to_string(opts->sessions) + ")");
  study->add_option("--threads", opts->run.threads,
                    "Worker threads (default " + std::to_string(opts->run.threads) + ")");
  study->add_flag("--resume", opts->run.resume,
                  "Keep the sessions already in OUT/trials.jsonl (same study; more sessions "
                  "than before run only the new ones)");
  study->add_option("--shard", *shard, "Run only shard K of N of the sessions, e.g. 2/3");
  auto reading = std::make_shared<std::string>("thesis");
  study
      ->add_option("--reading", *reading,
                   "thesis (default: a signed delay, no base delay, no step clipping) or hemline "
                   "(the delay only postpones, a base delay of pi/8, clipped steps)")
      ->check(CLI::IsMember({"thesis", "hemline"}));
  // The choices the thesis leaves open, for sensitivity runs (docs/policy.md).
  auto geometry_in = std::make_shared<policy::ToyGeometry>();
  auto phi_init = std::make_shared<std::optional<double>>();
  auto panels = std::make_shared<std::vector<std::string>>();
  study->add_option("--half-width", geometry_in->half_width,
                    "The success tube's half width (rad; default 0.2, not given by the thesis)");
  study->add_option("--phi-init", *phi_init,
                    "The initial control points (rad; default 1.4, not given by the thesis)");
  study->add_option("--panels", *panels,
                    "Only these panels (a-f; the findings then only for all panels)");
  study->callback([out, opts, shard, reading, geometry_in, phi_init, panels] {
    const fs::path dir = *out;
    fs::create_directories(dir);
    const json inputs = {{"reading", *reading},
                         {"panels", *panels},
                         {"phi_init", *phi_init ? json(**phi_init) : json(nullptr)},
                         {"half_width", geometry_in->half_width}};
    const std::vector<policy::StudyVariant> variants = study_variants(inputs);
    task::PolicyStudyOptions o = *opts;
    o.report = inputs.dump();
    o.run.dir = dir;
    if (!shard->empty()) o.run.shard = task::Shard::parse(*shard);
    o.run.progress = [last = -1.0](const task::StudyProgress& p) mutable {
      if (p.elapsed_s - last < 1.0 && p.done != p.total) return;  // at most once a second
      last = p.elapsed_s;
      std::cerr << "\rstudy: " << p.done << "/" << p.total << " sessions, "
                << task::format_duration(p.elapsed_s);
      if (p.eta_s >= 0 && p.done < p.total)
        std::cerr << ", ~" << task::format_duration(p.eta_s) << " left   ";
      std::cerr << std::flush;
    };
    const auto results = task::run_policy_study(variants, study_geometry(inputs), o);
    std::cerr << "\n";
    if (o.run.shard.count > 1) {
      // A shard holds some sessions of each variant: the curves are the merged study's.
      std::cout << "shard " << *shard << ": " << results.size() << " variants' sessions in "
                << (dir / "trials.jsonl").string()
                << "; hemline merge the shards for the figures and findings\n";
      return;
    }
    write_policy_outputs(dir, inputs, o.sessions, results);
  });
}

void report_policy(const fs::path& dir, const task::StudyRecord& record,
                   const task::StudyRun& run) {
  require(!record.report.empty(), dir.string(),
          ": the policy study's record has no 'report' (its inputs); run the study again");
  const json inputs = json::parse(record.report);
  const auto results = task::policy_results(study_variants(inputs), run);
  const int sessions =
      results.front().sessions.empty() ? 0 : static_cast<int>(results.front().sessions.size());
  write_policy_outputs(dir, inputs, sessions, results);
}

}  // namespace hemline::cli
