// `hemline policy cap-episode` and `hemline policy learn-cap`: the knit-cap task of thesis 6.3.3
// in the workcell (task/cap_learning.hpp).
#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>

#include "chart.hpp"
#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/io/output.hpp"
#include "hemline/task/cap_learning.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

std::vector<double> parse_control(const std::string& text) {
  std::vector<double> c;
  std::stringstream in(text);
  std::string tok;
  while (std::getline(in, tok, ',')) {
    char* end = nullptr;
    const double v = std::strtod(tok.c_str(), &end);
    require(end && *end == '\0' && end != tok.c_str(), "--control: '", tok,
            "' is not a number (expected comma-separated radians)");
    c.push_back(v);
  }
  return c;
}

/// The episode seen from the side (the head's sagittal plane, the face to the right): the head's
/// true surface there (grey), the fitted ellipsoid (black), the hands' path (blue) and the cap
/// after the firmness test (orange, its rim red) — thesis Figs 6.10c and 6.12.
void draw_cap_episode(const fs::path& stem, const task::CapScene& scene,
                      const task::CapEpisodeTrace& trace, const std::string& title) {
  const head::Ellipsoid& e = scene.estimate;
  const Eigen::Vector3d across = scene.face.cross(Eigen::Vector3d::UnitZ());
  auto side = [&](const Eigen::Vector3d& p) {
    return cv::Point2d((p - e.center).dot(scene.face), p.z());
  };
  const double z0 = e.center.z() - 0.25, z1 = e.center.z() + 0.2;
  Chart c(-0.225, 0.225, z0, z1);
  c.w = c.h = 520;
  c.right = 170;
  c.img = cv::Mat(c.h, c.w, CV_8UC3, cv::Scalar(255, 255, 255));
  c.title = title;
  c.xlabel = "towards the face (m)";
  c.ylabel = "height (m)";
  c.axes(4, 4);
  std::vector<cv::Point2d> truth;
  for (std::size_t i = 1; i < scene.colliders.size(); ++i) {
    if (const auto* m = std::get_if<sim::MeshShape>(&scene.colliders[i])) {
      for (const auto& p : m->collider->mesh().vertices)
        if (std::abs((p - e.center).dot(across)) < 0.004 && p.z() > z0) truth.push_back(side(p));
    } else if (const auto* el = std::get_if<sim::EllipsoidShape>(&scene.colliders[i])) {
      for (int k = 0; k < 360; ++k) {
        const double t = 2 * std::numbers::pi * k / 360;
        truth.push_back(side(el->center + el->axes.col(1) * el->radii.y() * std::cos(t) +
                             el->axes.col(2) * el->radii.z() * std::sin(t)));
      }
    }
  }
  c.dots(truth, "#bbbbbb", 1.2);
  std::vector<cv::Point2d> fit;
  for (int k = 0; k <= 360; ++k) {
    const double t = 2 * std::numbers::pi * k / 360;
    fit.push_back(side(e.center + e.v() * e.b * std::cos(t) + e.w() * e.c * std::sin(t)));
  }
  c.line(fit, "#000000", 1);
  std::vector<cv::Point2d> cap, rim, path;
  std::vector<cv::Point2d> release;
  for (const auto& p : trace.cap_at_release) release.push_back(side(p));
  c.dots(release, "#9ecae1", 1.2);
  for (const auto& p : trace.cap) cap.push_back(side(p));
  for (const int v : trace.rim) rim.push_back(side(trace.cap[v]));
  for (const auto& p : trace.right) path.push_back(side(p));
  c.dots(cap, "#ff7f0e", 1.5);
  c.dots(rim, "#d62728", 2);
  c.line(path, "#1f77b4", 2);
  c.legend(0, "head (truth)", "#bbbbbb");
  c.legend(1, "fitted ellipsoid", "#000000");
  c.legend(2, "hand path", "#1f77b4");
  c.legend(3, "cap at the end", "#ff7f0e");
  c.legend(4, "rim", "#d62728");
  c.legend(5, "cap at release", "#9ecae1");
  c.save(stem);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const auto i = static_cast<std::size_t>(pos);
  return i + 1 < v.size() ? v[i] + (pos - i) * (v[i + 1] - v[i]) : v[i];
}

struct LearnCapArgs {
  task::CapLearningOptions options;
  std::string out = "out/learn-cap";
  int sessions = 20;
  std::uint64_t first_seed = 10001;
  int threads = 2;
  bool resume = false;
  std::string shard, surrogate = "thesis", contact = "measured";
};

/// `policy learn-cap`'s outputs from its sessions: results.json, table.md, sessions.csv,
/// figure_6_11.{svg,png} (the learning curve) and, from the first learned session,
/// figure_6_10c.{svg,png} (its learned path) and figure_6_12_{perfect,folded}.{svg,png}.
int report_learn_cap(const fs::path& dir, const task::CapLearningOptions& o,
                     const task::StudyRun& run) {
  json sessions = json::array();
  std::ostringstream csv;
  csv << "session,seed,learned,episodes,stop,perfect,successful,failed,no_head,"
         "learning_slipped,learning_not_firm\n";
  std::vector<std::vector<double>> rewards;  // per session, per generation: mean −f
  int learned = 0, errors = 0, perfect = 0, successful = 0, failed = 0, no_head = 0, runs = 0;
  int slipped = 0, not_firm = 0, eval_slipped = 0, eval_not_firm = 0;
  std::vector<double> episodes_learned;
  const json* first = nullptr;
  std::vector<json> results;
  for (const auto& t : run.trials) {
    if (!t.ok()) {
      ++errors;
      std::cerr << "session " << t.index << " (seed " << t.seed << "): ERROR " << t.error << "\n";
      continue;
    }
    results.push_back(json::parse(t.result));
  }
  int k = 0;
  for (const auto& t : run.trials) {
    if (!t.ok()) continue;
    const json& j = results[static_cast<std::size_t>(k++)];
    int ls = 0, lnf = 0;
    std::vector<double> curve;
    for (const auto& g : j["generations"]) {
      double sum = 0;
      for (const auto& e : g["episodes"]) {
        sum -= e["value"].get<double>();
        ls += e["failure"] == "slipped";
        lnf += e["failure"] == "not_firm";
      }
      curve.push_back(sum / static_cast<double>(g["episodes"].size()));
    }
    rewards.push_back(curve);
    slipped += ls;
    not_firm += lnf;
    const json& c = j["counts"];
    perfect += c["perfect"].get<int>();
    successful += c["successful"].get<int>();
    failed += c["failed"].get<int>();
    no_head += c["no_head"].get<int>();
    eval_slipped += c["slipped"].get<int>();
    eval_not_firm += c["not_firm"].get<int>();
    runs += static_cast<int>(j["evaluation"].size());
    if (j["learned"].get<bool>()) {
      ++learned;
      episodes_learned.push_back(j["episodes"].get<double>());
      if (!first) first = &j;
    }
    csv << t.index << "," << t.seed << "," << j["learned"] << "," << j["episodes"] << ","
        << j["stop"].get<std::string>() << "," << c["perfect"] << "," << c["successful"] << ","
        << c["failed"] << "," << c["no_head"] << "," << ls << "," << lnf << "\n";
    sessions.push_back({{"session", t.index},
                        {"seed", t.seed},
                        {"learned", j["learned"]},
                        {"episodes", j["episodes"]},
                        {"stop", j["stop"]},
                        {"policy", j["policy"]},
                        {"head", j["head"]},
                        {"counts", c}});
  }
  const int n = static_cast<int>(results.size());
  const double median_episodes = episodes_learned.empty() ? NAN : quantile(episodes_learned, 0.5);
  const json summary = {
      {"sessions", n},
      {"errors", errors},
      {"learned", learned},
      {"median_episodes_to_stop", episodes_learned.empty() ? json(nullptr) : json(median_episodes)},
      {"evaluation",
       {{"runs", runs},
        {"perfect", perfect},
        {"successful", successful},
        {"failed", failed},
        {"no_head", no_head},
        {"slipped", eval_slipped},
        {"not_firm", eval_not_firm}}},
      {"learning_failures", {{"slipped", slipped}, {"not_firm", not_firm}}}};
  io::write_file_atomic(dir / "results.json",
                        json{{"summary", summary}, {"sessions", sessions}}.dump(2) + "\n");
  io::write_file_atomic(dir / "sessions.csv", csv.str());
  std::ostringstream md;
  char buf[512];
  md << "| | hemline (workcell, head " << o.head.head
     << ") | thesis (real robot) |\n|---|---|---|\n";
  std::snprintf(buf, sizeof buf, "| sessions that learned | %d / %d | 1 / 1 |\n", learned, n);
  md << buf;
  std::snprintf(buf, sizeof buf, "| episodes to the stop rule (median) | %.0f | 72 |\n",
                median_episodes);
  md << buf;
  std::snprintf(buf, sizeof buf,
                "| evaluation runs perfect / successful / failed | %d / %d / %d of %d | 5 / 5 / 0 "
                "of 10 |\n",
                perfect, successful, failed + no_head, runs);
  md << buf;
  std::snprintf(buf, sizeof buf,
                "| learning episodes failed: slipped (too much contact) / not firm (too little) "
                "| %d / %d | both seen |\n",
                slipped, not_firm);
  md << buf;
  io::write_file_atomic(dir / "table.md", md.str());
  std::cout << md.str();

  // Figure 6.11: the mean reward per generation; median and quartiles over the sessions still
  // learning in that generation.
  std::size_t gens = 0;
  for (const auto& r : rewards) gens = std::max(gens, r.size());
  if (gens > 0) {
    Chart c(1, static_cast<double>(std::max<std::size_t>(gens, 2)), -5, 21);
    c.title = "Fig 6.11: average reward (-f) per generation";
    c.xlabel = "generation (lambda = 9 episodes)";
    c.ylabel = "average reward";
    c.right = 190;
    c.axes(static_cast<int>(std::min<std::size_t>(std::max<std::size_t>(gens - 1, 1), 10)), 4);
    std::vector<cv::Point2d> lo, mid, hi;
    for (std::size_t g = 0; g < gens; ++g) {
      std::vector<double> v;
      for (const auto& r : rewards)
        if (g < r.size()) v.push_back(r[g]);
      lo.emplace_back(g + 1.0, quantile(v, 0.25));
      mid.emplace_back(g + 1.0, quantile(v, 0.5));
      hi.emplace_back(g + 1.0, quantile(v, 0.75));
    }
    c.band(lo, hi, kColours[0]);
    c.line(mid, kColours[0]);
    c.legend(0, "median over sessions", kColours[0]);
    c.legend(1, "quartiles", "#9ecae1");
    c.save(dir / "figure_6_11");
  }
  if (first) {
    // The first learned session's policy on its scene, once more with a trace (the same seeds:
    // the same episodes).
    const std::uint64_t seed = (*first)["seed"].get<std::uint64_t>();
    const task::CapScene scene = task::make_cap_scene(o.head, seed);
    task::CapEpisodeOptions eo = o.episode;
    eo.c_contact = o.learner.c_contact;
    const std::vector<double> policy = (*first)["policy"].get<std::vector<double>>();
    bool drew_perfect = false, drew_folded = false;
    for (int r = 0; r < o.evaluation_runs && !(drew_perfect && drew_folded); ++r) {
      const std::string result = (*first)["evaluation"][r]["result"].get<std::string>();
      const bool is_perfect = result == "perfect", is_folded = result == "successful";
      if (r > 0 && !(is_perfect && !drew_perfect) && !(is_folded && !drew_folded)) continue;
      task::CapEpisodeTrace trace;
      const task::CapPolicyEpisode e = task::run_cap_policy_episode(
          scene, eo, policy, task::cap_episode_seed(seed, o.episode_limit + r), &trace);
      if (r == 0)
        draw_cap_episode(
            dir / "figure_6_10c", scene, trace,
            "Fig 6.10c: the learned path (" + std::string(task::to_string(e.result)) + ")");
      if (is_perfect && !drew_perfect) {
        draw_cap_episode(dir / "figure_6_12_perfect", scene, trace, "Fig 6.12a: a perfect run");
        drew_perfect = true;
      }
      if (is_folded && !drew_folded) {
        draw_cap_episode(dir / "figure_6_12_folded", scene, trace,
                         "Fig 6.12b: successful, edge folded");
        drew_folded = true;
      }
    }
  }
  return errors;
}

}  // namespace

void add_policy_cap(CLI::App& policy) {
  auto* ep = policy.add_subcommand(
      "cap-episode", "Run one knit-cap episode of a head-centric policy in the workcell (6.3.3)");
  auto control = std::make_shared<std::string>("1.0,1.0,1.0,1.0,1.0,1.0");
  auto head = std::make_shared<task::CapHeadOptions>();
  auto eo = std::make_shared<task::CapEpisodeOptions>();
  auto seed = std::make_shared<std::uint64_t>(1);
  auto out = std::make_shared<std::string>();
  ep->add_option("--control", *control,
                 "The policy's control points phi (rad, comma-separated, each in [0, pi/2])");
  ep->add_option("--head", head->head,
                 "Head: lee_perry_smith (default), assistive_female, assistive_male or ellipsoid");
  ep->add_option("--x", head->x_m, "Head position x (m)");
  ep->add_option("--y", head->y_m, "Head position y (m)");
  ep->add_option("--yaw", head->yaw_deg, "Head yaw from facing the camera (deg)");
  ep->add_option("--seed", *seed, "Seed: the Kinect's noise and the cap's placement (default 1)");
  ep->add_option("--grip", eo->grip_force, "Finger force (N)");
  ep->add_option("--friction", eo->cap_friction, "Cap-head friction mu_s");
  ep->add_option("--tilt", eo->tilt, "Firmness-test tilt towards the face (rad)");
  ep->add_option("--speed", eo->hand_speed, "Hand speed (m/s)");
  ep->add_option("--json", *out, "Write the episode as JSON to this file");
  auto figure = std::make_shared<std::string>();
  ep->add_option("--figure", *figure,
                 "Write the side view (head, fit, hand path, cap at the end) to FILE.{svg,png}");
  ep->callback([=] {
    const task::CapScene scene = task::make_cap_scene(*head, *seed);
    task::CapEpisodeTrace trace;
    const task::CapPolicyEpisode e =
        task::run_cap_policy_episode(scene, *eo, parse_control(*control), *seed, &trace);
    if (!figure->empty())
      draw_cap_episode(*figure, scene, trace,
                       std::string("cap episode: ") + task::to_string(e.result));
    const std::string text = task::to_json(e);
    if (!out->empty()) io::write_file_atomic(*out, text + "\n");
    std::cout << text << "\n";
  });

  auto* learn = policy.add_subcommand(
      "learn-cap",
      "Learn to put a knit cap on a head in the workcell: sessions of surrogate-assisted "
      "Active-CMA-ES over head-centric B-spline policies (thesis 6.3.3; resumable)");
  auto a = std::make_shared<LearnCapArgs>();
  learn->add_option("--out", a->out, "Output directory (default out/learn-cap)");
  learn->add_option("--sessions", a->sessions, "Learning sessions (default 20)");
  learn->add_option("--first-seed", a->first_seed,
                    "Session k has seed FIRST + k (default 10001: test seeds)");
  learn->add_option("--threads", a->threads, "Sessions in parallel (default 2)");
  learn->add_flag("--resume", a->resume, "Keep the sessions already in OUT/trials.jsonl");
  learn->add_option("--shard", a->shard, "Run only shard K of N of the sessions, e.g. 2/3");
  learn->add_option("--head", a->options.head.head,
                    "Head: lee_perry_smith (default), assistive_female, assistive_male, ellipsoid");
  learn->add_option("--episode-limit", a->options.episode_limit,
                    "Real episodes per session before giving up (default 150)");
  learn->add_option("--evaluation-runs", a->options.evaluation_runs,
                    "Runs of the learned policy (default 10)");
  learn
      ->add_option("--surrogate", a->surrogate,
                   "thesis (Euclidean k-NN, k = 2, lambda_pre = 60, default) or corrected "
                   "(hemline's scheme: Mahalanobis k-NN, half pre-selected, clipped steps)")
      ->check(CLI::IsMember({"thesis", "corrected"}));
  learn
      ->add_option("--contact", a->contact,
                   "Contact term of eq. 6.9: measured (default) or phi_mean (the thesis's)")
      ->check(CLI::IsMember({"measured", "phi_mean"}));
  learn->callback([a] {
    task::CapLearningOptions o = a->options;
    if (o.head.shared_data.empty() && o.head.head != "ellipsoid")
      o.head.shared_data = shared_data_dir();
    o.episode.contact_term = task::parse_contact_term(a->contact);
    if (a->surrogate == "corrected") {
      const int k = o.learner.surrogate.k;
      o.learner.surrogate = policy::SurrogateOptions{};
      o.learner.surrogate.preselect = 60;
      o.learner.surrogate.k = k;
      o.learner.correction = policy::PreselectionCorrection::MahalanobisClip;
    }
    const fs::path dir = a->out;
    fs::create_directories(dir);
    task::StudyOptions so;
    so.dir = dir;
    so.threads = a->threads;
    so.resume = a->resume;
    if (!a->shard.empty()) so.shard = task::Shard::parse(a->shard);
    so.progress = progress_printer("session", [](const json& j) {
      const json& c = j["counts"];
      return std::string(j["learned"].get<bool>() ? "learned" : "not learned") + " after " +
             j["episodes"].dump() + " episodes; evaluation " + c["perfect"].dump() + " perfect, " +
             c["successful"].dump() + " successful, " + c["failed"].dump() + " failed";
    });
    const task::StudyRun run = task::run_cap_learning_study(o, a->sessions, a->first_seed, so);
    if (so.shard.count > 1) {
      std::cout << "shard " << a->shard << ": sessions in " << (dir / "trials.jsonl").string()
                << "\n";
      return;
    }
    const int errors = report_learn_cap(dir, o, run);
    std::cout << "wrote results.json, table.md, sessions.csv, figure_6_11, figure_6_10c, "
                 "figure_6_12_* to "
              << dir.string() << "\n";
    require(errors == 0, errors, " session(s) failed with an error (see above)");
  });
}

}  // namespace hemline::cli
