// hemline policy …: the policy search of thesis chapter 6.
//   pipe   Active-CMA-ES (optionally surrogate-assisted) behind the text pipe protocol of
//          ../shared/peers/cmaes/bench.py, so that the benchmark drives it like its peers.
//   study  the toy-problem hyperparameter study of Figure 6.8 (added by add_policy_study).
#include <ctime>
#include <iostream>
#include <sstream>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/policy/surrogate.hpp"

namespace hemline::cli {

namespace {

double cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

struct PipeOptions {
  bool passive = false;
  int preselect = 0;
  int k = 5;
  double replace = 0;
  std::string correction = "clip";
  std::string mode = "rank";
  std::string metric = "mahalanobis";
  std::size_t archive = 2000;
  double min_tau = 0.3;
  double share = 0.5;
};

policy::PreselectionCorrection parse_correction(const std::string& s) {
  if (s == "clip") return policy::PreselectionCorrection::MahalanobisClip;
  if (s == "none") return policy::PreselectionCorrection::None;
  fail("--correction '", s, "' is not one of clip, none");
}

// One run of the protocol on stdin/stdout.
void run_pipe(const PipeOptions& po) {
  std::string word;
  int n = 0, popsize = 0;
  long seed = 0, maxevals = 0;
  std::cin >> word >> n >> seed >> maxevals >> popsize;
  require(std::cin && word == "INIT", "pipe: expected 'INIT n seed maxevals popsize'");
  policy::Vector x0(n);
  std::cin >> word;
  require(word == "X0", "pipe: expected 'X0 …', got '", word, "'");
  for (int i = 0; i < n; ++i) std::cin >> x0[i];
  double sigma0 = 0;
  std::cin >> word >> sigma0;
  require(std::cin && word == "SIGMA0", "pipe: expected 'SIGMA0 s'");
  policy::CmaesOptions co;
  co.seed = static_cast<std::uint64_t>(seed);
  co.population = popsize;
  co.active = !po.passive;
  co.correction = parse_correction(po.correction);
  policy::SurrogateOptions so;
  so.preselect = po.preselect;
  so.k = po.k;
  so.replace_share = po.replace;
  so.max_archive = po.archive;
  so.min_rank_correlation = po.min_tau;
  so.preselect_share = po.share;
  require(po.mode == "length" || po.mode == "rank", "--mode '", po.mode,
          "' is not one of length, rank");
  so.mode = po.mode == "length" ? policy::PreselectionMode::LengthPreserving
                                : policy::PreselectionMode::Rank;
  require(po.metric == "mahalanobis" || po.metric == "euclidean", "--metric '", po.metric,
          "' is not one of mahalanobis, euclidean");
  so.metric = po.metric == "mahalanobis" ? policy::SurrogateMetric::Mahalanobis
                                         : policy::SurrogateMetric::Euclidean;
  double cpu = 0;
  double t0 = cpu_seconds();
  policy::SurrogateCmaes es(x0, sigma0, co, so);
  cpu += cpu_seconds() - t0;
  std::vector<double> values;
  std::cout.precision(17);
  bool stopped = false;
  while (es.stop() == policy::StopReason::None) {
    t0 = cpu_seconds();
    const auto& xs = es.ask();
    cpu += cpu_seconds() - t0;
    std::ostringstream msg;
    msg.precision(17);
    msg << "ASK " << xs.size() << "\n";
    for (const auto& x : xs) {
      for (int i = 0; i < n; ++i) msg << (i ? " " : "") << x[i];
      msg << "\n";
    }
    std::cout << msg.str() << std::flush;
    word.clear();
    std::cin >> word;
    require(static_cast<bool>(std::cin), "pipe: the peer closed the pipe (expected TELL or STOP)");
    if (word == "STOP") {
      stopped = true;
      break;
    }
    require(word == "TELL", "pipe: expected TELL or STOP, got '", word, "'");
    values.resize(xs.size());
    for (std::size_t k = 0; k < values.size(); ++k) {
      std::string tok;
      std::cin >> tok;
      require(static_cast<bool>(std::cin), "pipe: TELL ended after ", k, " of ", values.size(),
              " values (the peer closed the pipe?)");
      char* end = nullptr;
      values[k] = std::strtod(tok.c_str(), &end);  // accepts nan / inf
      require(end && *end == '\0' && end != tok.c_str(), "pipe: TELL value ", k, " '", tok,
              "' is not a number");
    }
    t0 = cpu_seconds();
    es.tell(values);
    cpu += cpu_seconds() - t0;
  }
  if (!stopped) std::cout << "END\n";
  std::cout << "STAT " << es.cmaes().generations() << " " << cpu << "\n" << std::flush;
}

}  // namespace

void add_policy(CLI::App& app) {
  auto* policy = app.add_subcommand("policy", "Policy search (thesis chapter 6)");
  policy->require_subcommand(1);
  auto* pipe = policy->add_subcommand(
      "pipe",
      "Active-CMA-ES behind the pipe protocol of ../shared/peers/cmaes/bench.py (ext:"
      "\"hemline policy pipe\")");
  auto po = std::make_shared<PipeOptions>();
  pipe->add_flag("--passive", po->passive, "Passive CMA-ES (no negative weights)");
  pipe->add_option("--preselect", po->preselect,
                   "lambda_pre: k-NN pre-selection from this many candidates (0 = off)");
  pipe->add_option("--k", po->k, "Neighbours of the k-NN surrogate (default 5)");
  pipe->add_option("--replace", po->replace, "Share of evaluations replaced by the surrogate");
  pipe->add_option("--correction", po->correction,
                   "Pre-selection correction: clip (default), none");
  pipe->add_option("--mode", po->mode, "Pre-selection: rank (default), length (length-preserving)");
  pipe->add_option("--metric", po->metric, "k-NN distance: mahalanobis (default), euclidean");
  pipe->add_option(
      "--min-tau", po->min_tau,
      "Use the model only after a generation where its Kendall tau >= this (0.3; -1 = always)");
  pipe->add_option("--share", po->share, "Share of the population chosen by the model (0.5)");
  pipe->add_option("--archive", po->archive, "Newest real evaluations kept by the model (2000)");
  pipe->callback([po] { run_pipe(*po); });
  add_policy_study(*policy);
  add_policy_cap(*policy);
}

}  // namespace hemline::cli
