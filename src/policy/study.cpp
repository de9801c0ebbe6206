#include "hemline/policy/study.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include "hemline/core/error.hpp"
#include "hemline/core/hash.hpp"

namespace hemline::policy {

namespace {

constexpr double kPi = std::numbers::pi;

std::string geometry_text(const ToyGeometry& g) {
  return to_message("geometry phi_back=", g.phi_back, ";phi_min=", g.phi_min,
                    ";theta_min=", g.theta_min, ";phi_front=", g.phi_front,
                    ";half_width=", g.half_width, ";gap=", g.gap, ";samples=", g.samples);
}

double median_of(std::vector<int> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

}  // namespace

SurrogateOptions thesis_surrogate() {
  SurrogateOptions o;
  o.preselect = 60;
  o.k = 2;
  o.mode = PreselectionMode::Rank;
  o.metric = SurrogateMetric::Euclidean;
  o.preselect_share = 1;
  o.min_rank_correlation = -1;
  return o;
}

void validate(const LearnerSettings& s) {
  require(s.control_points >= 4, "LearnerSettings: control_points N = ", s.control_points,
          " must be >= 4 (cubic B-spline)");
  require(std::isfinite(s.sigma0) && s.sigma0 > 0, "LearnerSettings: sigma0 = ", s.sigma0,
          " must be finite and > 0");
  require(std::isfinite(s.phi_init) && s.phi_init >= 0 && s.phi_init <= kPi / 2,
          "LearnerSettings: phi_init = ", s.phi_init, " must be in [0, pi/2]");
  require(s.episode_limit >= 1, "LearnerSettings: episode_limit = ", s.episode_limit,
          " must be >= 1");
  ToyProblem p;
  p.c_contact = s.c_contact;
  p.sigma_delay = s.sigma_delay;
  validate(p);
}

SessionResult run_session(const ToyGeometry& geometry, const LearnerSettings& s,
                          std::uint64_t seed) {
  validate(geometry);
  validate(s);
  const int n = s.control_points;
  ToyProblem problem;
  problem.geometry = geometry;
  problem.c_contact = s.c_contact;
  problem.sigma_delay = s.sigma_delay;
  CmaesOptions co;
  co.seed = seed;
  co.bounds = Bounds{Vector::Zero(n), Vector::Constant(n, kPi / 2)};
  SurrogateCmaes es(Vector::Constant(n, s.phi_init), s.sigma0, co, s.surrogate);
  std::mt19937_64 rng(splitmix64(seed ^ 0xD1B54A32D192ED03ULL));
  SessionResult r;
  std::vector<double> values;
  while (true) {
    const auto& xs = es.ask();
    values.clear();
    for (const auto& x : xs) {
      if (r.episodes >= s.episode_limit) return r;
      values.push_back(
          toy_episode(problem, std::span<const double>(x.data(), x.size()), rng).value);
      ++r.episodes;
    }
    es.tell(values);
    const Vector m = es.mean();
    if (toy_success(geometry, std::span<const double>(m.data(), m.size()))) {
      r.solved = true;
      return r;
    }
    if (es.stop() != StopReason::None) {
      r.stop = es.stop();
      return r;
    }
  }
}

std::string StudyVariant::key() const {
  const auto& s = settings;
  return to_message(
      "N=", s.control_points, ";c=", s.c_contact, ";sigma0=", s.sigma0,
      ";pre=", s.surrogate.preselect, ";replace=", s.surrogate.replace_share, ";k=", s.surrogate.k,
      ";delay=", s.sigma_delay, ";mode=", static_cast<int>(s.surrogate.mode),
      ";metric=", static_cast<int>(s.surrogate.metric), ";share=", s.surrogate.preselect_share,
      ";tau=", s.surrogate.min_rank_correlation, ";init=", s.phi_init, ";limit=", s.episode_limit);
}

std::vector<StudyVariant> figure_6_8_variants() {
  std::vector<StudyVariant> v;
  const LearnerSettings base;
  auto add = [&](const std::string& panel, const std::string& label, auto&& edit) {
    StudyVariant sv{panel, label, base};
    edit(sv.settings);
    v.push_back(sv);
  };
  for (const int N : {4, 5, 6, 8, 10})
    add("a", to_message("N = ", N), [&](LearnerSettings& s) { s.control_points = N; });
  for (const char* c : {"0.01", "0.1", "0.3", "0.5", "0.7", "0.9"})
    add("b", std::string("c_contact = ") + c,
        [&](LearnerSettings& s) { s.c_contact = std::strtod(c, nullptr); });
  for (const int d : {32, 16, 8, 4, 2})
    add("c", to_message("sigma0 = pi/", d), [&](LearnerSettings& s) { s.sigma0 = kPi / d; });
  add("d", "no surrogate", [](LearnerSettings& s) { s.surrogate.preselect = 0; });
  add("d", "pre-select 20", [](LearnerSettings& s) { s.surrogate.preselect = 20; });
  add("d", "pre-select 60", [](LearnerSettings&) {});
  add("d", "pre 60, corrected", [](LearnerSettings& s) {
    const int k = s.surrogate.k;
    s.surrogate = SurrogateOptions{};
    s.surrogate.preselect = 60;
    s.surrogate.k = k;
  });
  add("d", "pre 60 + 1/3 repl.", [](LearnerSettings& s) { s.surrogate.replace_share = 1.0 / 3; });
  add("d", "1/3 replaced", [](LearnerSettings& s) {
    s.surrogate.preselect = 0;
    s.surrogate.replace_share = 1.0 / 3;
  });
  for (const int k : {1, 2, 5, 10})
    add("e", to_message("k = ", k), [&](LearnerSettings& s) { s.surrogate.k = k; });
  add("f", "sigma_delay = 0", [](LearnerSettings& s) { s.sigma_delay = 0; });
  for (const int d : {16, 8, 4, 2})
    add("f", to_message("sigma_delay = pi/", d),
        [&](LearnerSettings& s) { s.sigma_delay = kPi / d; });
  return v;
}

std::string to_text(const ToyGeometry& g) {
  return geometry_text(g);
}

std::uint64_t session_seed(const StudyVariant& v, int session) {
  return splitmix64(fnv1a(v.key()) ^ splitmix64(static_cast<std::uint64_t>(session)));
}

VariantResult summarize_variant(const StudyVariant& v, std::vector<SessionResult> sessions) {
  require(!sessions.empty(), "summarize_variant: no sessions of '", v.label, "'");
  VariantResult vr;
  vr.variant = v;
  vr.sessions = std::move(sessions);
  const int limit = v.settings.episode_limit;
  const double n = static_cast<double>(vr.sessions.size());
  std::vector<int> counts(limit + 1, 0), solved_eps;
  for (const auto& r : vr.sessions) {
    if (!r.solved) continue;
    solved_eps.push_back(r.episodes);
    ++counts[std::min(r.episodes, limit)];
  }
  vr.solved_after.resize(limit + 1);
  int acc = 0;
  for (int e = 0; e <= limit; ++e) {
    acc += counts[e];
    vr.solved_after[e] = static_cast<double>(acc) / n;
  }
  vr.solved_share = vr.solved_after.back();
  vr.median_episodes = median_of(solved_eps);
  return vr;
}

std::vector<Finding> check_findings(const std::vector<VariantResult>& results) {
  auto get = [&](const std::string& panel, const std::string& label) -> const VariantResult& {
    for (const auto& r : results)
      if (r.variant.panel == panel && r.variant.label == label) return r;
    fail("check_findings: panel ", panel, " has no variant '", label, "'");
  };
  auto pct = [](double x) { return to_message(std::lround(100 * x), " %"); };
  auto med = [](double x) { return std::isnan(x) ? std::string("-") : to_message(std::lround(x)); };
  std::vector<Finding> f;
  {
    const auto &n4 = get("a", "N = 4"), &n6 = get("a", "N = 6"), &n10 = get("a", "N = 10");
    f.push_back({"a", "N trades speed for premature convergence (low N: faster, fewer solved)",
                 to_message("median episodes N=4/6/10: ", med(n4.median_episodes), "/",
                            med(n6.median_episodes), "/", med(n10.median_episodes),
                            "; solved: ", pct(n4.solved_share), "/", pct(n6.solved_share), "/",
                            pct(n10.solved_share)),
                 n4.median_episodes < n10.median_episodes && n4.solved_share < n6.solved_share});
  }
  {
    double lo = 1, hi = 0, mlo = 1e9, mhi = 0;
    std::string m;
    for (const char* c : {"0.01", "0.1", "0.3", "0.5"}) {
      const auto& r = get("b", std::string("c_contact = ") + c);
      lo = std::min(lo, r.solved_share);
      hi = std::max(hi, r.solved_share);
      mlo = std::min(mlo, r.median_episodes);
      mhi = std::max(mhi, r.median_episodes);
      m += to_message(c, ": ", pct(r.solved_share), " (median ", med(r.median_episodes), "); ");
    }
    f.push_back({"b", "c_contact has little influence for c_contact <= 0.5",
                 m + "spread of solved share " + pct(hi - lo),
                 hi - lo <= 0.05 && mhi <= 1.25 * mlo});
  }
  {
    double lo = 1, hi = 0;
    std::string m;
    for (const char* d : {"32", "16", "8", "4", "2"}) {
      const auto& r = get("c", std::string("sigma0 = pi/") + d);
      lo = std::min(lo, r.solved_share);
      hi = std::max(hi, r.solved_share);
      m += to_message("pi/", d, ": ", pct(r.solved_share), " (median ", med(r.median_episodes),
                      "); ");
    }
    f.push_back({"c", "robust to sigma0", m + "spread " + pct(hi - lo), hi - lo <= 0.1});
  }
  const auto& none = get("d", "no surrogate");
  const auto& pre60 = get("d", "pre-select 60");
  const auto& repl = get("d", "pre 60 + 1/3 repl.");
  f.push_back(
      {"d", "pre-selection with lambda_pre = 60 speeds learning greatly",
       to_message("median episodes: no surrogate ", med(none.median_episodes), ", lambda_pre 60 ",
                  med(pre60.median_episodes), " (", none.median_episodes / pre60.median_episodes,
                  "x); solved ", pct(none.solved_share), " vs ", pct(pre60.solved_share)),
       none.median_episodes >= 1.5 * pre60.median_episodes &&
           pre60.solved_share >= none.solved_share - 0.02});
  f.push_back({"d", "replacing evaluations raises premature convergence",
               to_message("solved: pre-selection 60 ", pct(pre60.solved_share), ", + 1/3 replaced ",
                          pct(repl.solved_share)),
               repl.solved_share < pre60.solved_share - 0.02});
  {
    const auto &k2 = get("e", "k = 2"), &k10 = get("e", "k = 10");
    f.push_back(
        {"e", "small k (k = 2) slightly better",
         to_message("k=2: ", pct(k2.solved_share), " (median ", med(k2.median_episodes),
                    "), k=10: ", pct(k10.solved_share), " (median ", med(k10.median_episodes), ")"),
         k2.solved_share >= k10.solved_share - 0.01 && k2.median_episodes <= k10.median_episodes});
  }
  {
    const auto &d0 = get("f", "sigma_delay = 0"), &d4 = get("f", "sigma_delay = pi/4");
    f.push_back({"f", "robust to sigma_delay <= pi/4",
                 to_message("solved: 0: ", pct(d0.solved_share), ", pi/4: ", pct(d4.solved_share),
                            "; median ", med(d0.median_episodes), " vs ", med(d4.median_episodes)),
                 d4.solved_share >= d0.solved_share - 0.05});
  }
  return f;
}

}  // namespace hemline::policy
