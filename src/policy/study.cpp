#include "hemline/policy/study.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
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
  p.delay_mode = s.delay_mode;
  validate(p);
}

const char* to_string(StudyReading r) {
  return r == StudyReading::Thesis ? "thesis" : "hemline";
}

StudyReading parse_study_reading(const std::string& name) {
  if (name == "thesis") return StudyReading::Thesis;
  if (name == "hemline") return StudyReading::Hemline;
  fail("study reading '", name, "' is unknown; allowed: thesis, hemline");
}

LearnerSettings learner_settings(StudyReading reading) {
  LearnerSettings s;
  if (reading == StudyReading::Hemline) {
    s.sigma_delay = kPi / 8;
    s.delay_mode = DelayMode::Postpone;
    s.correction = PreselectionCorrection::MahalanobisClip;
  }
  return s;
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
  problem.delay_mode = s.delay_mode;
  CmaesOptions co;
  co.seed = seed;
  co.correction = s.correction;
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
      ";tau=", s.surrogate.min_rank_correlation, ";init=", s.phi_init, ";limit=", s.episode_limit,
      // Added only where they differ from hemline's earlier reading, whose keys (and so session
      // seeds and results) stay as they were.
      s.delay_mode == DelayMode::Postpone ? "" : ";delay_mode=signed",
      s.correction == PreselectionCorrection::MahalanobisClip ? "" : ";correction=none");
}

std::vector<StudyVariant> figure_6_8_variants(StudyReading reading) {
  std::vector<StudyVariant> v;
  const LearnerSettings base = learner_settings(reading);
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
    s.correction = PreselectionCorrection::MahalanobisClip;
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

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::Holds:
      return "holds";
    case Verdict::Differs:
      return "differs";
    case Verdict::Undecided:
      return "undecided";
  }
  return "?";
}

Interval wilson_interval(int k, int n) {
  require(n >= 1 && k >= 0 && k <= n, "wilson_interval: k = ", k, ", n = ", n);
  const double z = 1.96, p = static_cast<double>(k) / n, z2n = z * z / n;
  const double c = (p + z2n / 2) / (1 + z2n);
  const double h = z / (1 + z2n) * std::sqrt(p * (1 - p) / n + z2n / (4 * n));
  return {std::max(0.0, c - h), std::min(1.0, c + h)};
}

Interval share_difference(double pa, int na, double pb, int nb) {
  require(na >= 1 && nb >= 1, "share_difference: empty sample");
  const double d = pb - pa;
  const double se = std::sqrt(pa * (1 - pa) / na + pb * (1 - pb) / nb);
  return {d - 1.96 * se, d + 1.96 * se};
}

namespace {

constexpr int kBootstrap = 2000;

double median_d(std::vector<int>& v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

Interval percentile(std::vector<double> draws) {
  std::sort(draws.begin(), draws.end());
  const auto at = [&](double q) {
    return draws[static_cast<std::size_t>(q * static_cast<double>(draws.size() - 1))];
  };
  return {at(0.025), at(0.975)};
}

std::vector<int> resample(const std::vector<int>& v, std::mt19937_64& rng) {
  std::uniform_int_distribution<std::size_t> pick(0, v.size() - 1);
  std::vector<int> r(v.size());
  for (auto& x : r) x = v[pick(rng)];
  return r;
}

}  // namespace

Interval median_interval(const std::vector<int>& values, std::uint64_t seed) {
  if (values.empty()) return {std::nan(""), std::nan("")};
  std::mt19937_64 rng(seed);
  std::vector<double> d(kBootstrap);
  for (auto& x : d) {
    auto r = resample(values, rng);
    x = median_d(r);
  }
  return percentile(std::move(d));
}

Interval median_difference(const std::vector<int>& a, const std::vector<int>& b,
                           std::uint64_t seed) {
  if (a.empty() || b.empty()) return {std::nan(""), std::nan("")};
  std::mt19937_64 rng(seed);
  std::vector<double> d(kBootstrap);
  for (auto& x : d) {
    auto ra = resample(a, rng), rb = resample(b, rng);
    x = median_d(rb) - median_d(ra);
  }
  return percentile(std::move(d));
}

std::vector<Finding> check_findings(const std::vector<VariantResult>& results) {
  auto get = [&](const std::string& panel, const std::string& label) -> const VariantResult& {
    for (const auto& r : results)
      if (r.variant.panel == panel && r.variant.label == label) return r;
    fail("check_findings: panel ", panel, " has no variant '", label, "'");
  };
  auto n_of = [](const VariantResult& r) { return static_cast<int>(r.sessions.size()); };
  auto solved_eps = [](const VariantResult& r) {
    std::vector<int> e;
    for (const auto& s : r.sessions)
      if (s.solved) e.push_back(s.episodes);
    return e;
  };
  auto pct = [](double x) { return to_message(std::lround(100 * x), " %"); };
  auto share = [&](const VariantResult& r) {
    const Interval w =
        wilson_interval(static_cast<int>(std::lround(r.solved_share * n_of(r))), n_of(r));
    return to_message(pct(r.solved_share), " [", pct(w.lo), ", ", pct(w.hi), "]");
  };
  auto med = [&](const VariantResult& r) {
    if (std::isnan(r.median_episodes)) return std::string("-");
    const Interval m = median_interval(solved_eps(r), 1);
    return to_message(std::lround(r.median_episodes), " [", std::lround(m.lo), ", ",
                      std::lround(m.hi), "]");
  };
  auto diff = [&](const VariantResult& a, const VariantResult& b) {  // p_b − p_a
    return share_difference(a.solved_share, n_of(a), b.solved_share, n_of(b));
  };
  auto points = [](const Interval& i) {
    return to_message("[", std::lround(100 * i.lo), ", ", std::lround(100 * i.hi), "] points");
  };
  // "the effect exceeds `holds_above`": holds if the whole interval lies above it, differs if the
  // whole interval lies below `differs_below` (the effect absent or reversed), else undecided.
  auto above = [](const Interval& i, double holds_above, double differs_below) {
    return i.lo > holds_above     ? Verdict::Holds
           : i.hi < differs_below ? Verdict::Differs
                                  : Verdict::Undecided;
  };
  // "a is worse than b" (b − a > 0), differing below `negligible`.
  auto better = [&](const Interval& i, double negligible) { return above(i, 0, negligible); };
  // "little influence": every pairwise difference within ±margin.
  auto alike = [&](const std::vector<const VariantResult*>& rs, double margin, std::string& m) {
    bool all_in = true, some_out = false;
    for (std::size_t i = 0; i < rs.size(); ++i)
      for (std::size_t j = i + 1; j < rs.size(); ++j) {
        const Interval d = diff(*rs[i], *rs[j]);
        all_in = all_in && d.lo >= -margin && d.hi <= margin;
        some_out = some_out || d.lo > margin || d.hi < -margin;
      }
    for (const auto* r : rs) m += to_message(r->variant.label, ": ", share(*r), "; ");
    return all_in ? Verdict::Holds : some_out ? Verdict::Differs : Verdict::Undecided;
  };
  auto both = [](Verdict a, Verdict b) {
    if (a == Verdict::Differs || b == Verdict::Differs) return Verdict::Differs;
    if (a == Verdict::Holds && b == Verdict::Holds) return Verdict::Holds;
    return Verdict::Undecided;
  };
  std::vector<Finding> f;
  {
    const auto &n4 = get("a", "N = 4"), &n6 = get("a", "N = 6"), &n10 = get("a", "N = 10");
    const Interval faster = median_difference(solved_eps(n4), solved_eps(n10), 2);  // m10 − m4
    const Interval premature = diff(n4, n6);                                        // p6 − p4
    f.push_back({"a", "N trades speed for premature convergence (low N: faster, fewer solved)",
                 to_message("median episodes N=4/10: ", med(n4), " / ", med(n10), " (difference [",
                            std::lround(faster.lo), ", ", std::lround(faster.hi),
                            "]); solved N=4/6: ", share(n4), " / ", share(n6),
                            " (N=6 − N=4: ", points(premature), ")"),
                 both(better(faster, 2.0), better(premature, 0.02))});
  }
  {
    std::string m;
    std::vector<const VariantResult*> rs;
    for (const char* c : {"0.01", "0.1", "0.3", "0.5"})
      rs.push_back(&get("b", std::string("c_contact = ") + c));
    const Verdict v = alike(rs, 0.05, m);
    f.push_back({"b", "c_contact has little influence for c_contact <= 0.5",
                 m + "every difference within 5 points?", v});
  }
  {
    std::string m;
    std::vector<const VariantResult*> rs;
    for (const char* d : {"32", "16", "8", "4", "2"})
      rs.push_back(&get("c", std::string("sigma0 = pi/") + d));
    const Verdict v = alike(rs, 0.05, m);
    f.push_back({"c", "robust to sigma0", m + "every difference within 5 points?", v});
  }
  const auto& none = get("d", "no surrogate");
  const auto& pre60 = get("d", "pre-select 60");
  const auto& repl = get("d", "1/3 replaced");
  {
    const Interval gain = median_difference(solved_eps(pre60), solved_eps(none), 3);  // none − pre
    const Interval solved = diff(none, pre60);  // p_pre − p_none
    const Verdict speed = above(gain, 0, 2);
    const Verdict not_worse = above(solved, -0.02, -0.02);
    f.push_back({"d", "pre-selection with lambda_pre = 60 speeds learning greatly",
                 to_message("median episodes: no surrogate ", med(none), ", lambda_pre 60 ",
                            med(pre60), " (difference [", std::lround(gain.lo), ", ",
                            std::lround(gain.hi), "]); solved ", share(none), " vs ", share(pre60)),
                 both(speed, not_worse)});
  }
  f.push_back({"d",
               "replacing evaluations raises premature convergence (against pure pre-selection)",
               to_message("solved: pre-selection 60 ", share(pre60), ", 1/3 replaced ", share(repl),
                          " (pre − replaced: ", points(diff(repl, pre60)), ")"),
               better(diff(repl, pre60), 0.02)});
  {
    const auto &k2 = get("e", "k = 2"), &k10 = get("e", "k = 10");
    const Interval speed = median_difference(solved_eps(k2), solved_eps(k10), 4);  // m10 − m2
    const Interval solved = diff(k10, k2);                                         // p2 − p10
    const Verdict faster = above(speed, 0, 0);
    const Verdict not_worse = above(solved, -0.02, -0.02);
    f.push_back({"e", "small k (k = 2) slightly better",
                 to_message("k=2: ", share(k2), ", median ", med(k2), "; k=10: ", share(k10),
                            ", median ", med(k10), " (k=10 − k=2: [", std::lround(speed.lo), ", ",
                            std::lround(speed.hi), "] episodes)"),
                 both(faster, not_worse)});
  }
  {
    std::string m;
    std::vector<const VariantResult*> rs;
    for (const char* d :
         {"sigma_delay = 0", "sigma_delay = pi/16", "sigma_delay = pi/8", "sigma_delay = pi/4"})
      rs.push_back(&get("f", d));
    const Verdict v = alike(rs, 0.05, m);
    f.push_back({"f", "robust to sigma_delay <= pi/4", m + "every difference within 5 points?", v});
  }
  return f;
}

}  // namespace hemline::policy
