#include "hemline/policy/study.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>
#include <thread>

#include "hemline/core/error.hpp"
#include "hemline/core/hash.hpp"

namespace hemline::policy {

namespace {

constexpr double kPi = std::numbers::pi;

std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 1469598103934665603ULL;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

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

std::vector<VariantResult> run_study(const std::vector<StudyVariant>& variants,
                                     const ToyGeometry& geometry, const StudyOptions& options) {
  require(options.sessions >= 1, "run_study: sessions = ", options.sessions, " must be >= 1");
  require(options.threads >= 0, "run_study: threads = ", options.threads, " must be >= 0");
  require(!variants.empty(), "run_study: no variants");
  validate(geometry);
  // Unique keys (a setting that appears in several panels runs once).
  std::vector<std::string> keys;
  std::map<std::string, int> key_index;
  std::vector<const LearnerSettings*> key_settings;
  for (const auto& v : variants) {
    validate(v.settings);
    const std::string k = v.key();
    if (key_index.emplace(k, static_cast<int>(keys.size())).second) {
      keys.push_back(k);
      key_settings.push_back(&v.settings);
    }
  }
  const int nk = static_cast<int>(keys.size());
  const int sessions = options.sessions;
  std::vector<std::vector<SessionResult>> res(nk, std::vector<SessionResult>(sessions));
  std::vector<std::vector<char>> done(nk, std::vector<char>(sessions, 0));
  std::string fingerprint_text = geometry_text(geometry);
  for (const auto& k : keys) fingerprint_text += "\n" + k;
  const std::string fingerprint = to_message(std::hex, fnv1a(fingerprint_text));

  // Resume.
  std::ofstream csv;
  std::filesystem::path csv_path;
  if (!options.out.empty()) {
    std::filesystem::create_directories(options.out);
    csv_path = options.out / "sessions.csv";
    std::string valid;  // the complete lines to keep
    if (std::filesystem::exists(csv_path)) {
      std::ifstream in(csv_path, std::ios::binary);
      std::stringstream ss;
      ss << in.rdbuf();
      const std::string text = ss.str();
      std::size_t pos = 0;
      int line_no = 0;
      while (pos < text.size()) {
        const std::size_t nl = text.find('\n', pos);
        if (nl == std::string::npos) break;  // truncated last line (interrupted write): dropped
        const std::string line = text.substr(pos, nl - pos);
        pos = nl + 1;
        ++line_no;
        auto bad = [&](const std::string& why) {
          fail("run_study: resume file ", csv_path.string(), " line ", line_no, ": ", why);
        };
        if (line_no == 1) {
          if (line != "# hemline policy study v1") bad("not a hemline study file");
        } else if (line_no == 2) {
          if (line != "# fingerprint " + fingerprint)
            bad(to_message("written by another study ('", line, "', this study has fingerprint ",
                           fingerprint, "): use another --out directory"));
        } else if (line_no == 3) {
          if (line != "variant,session,solved,episodes,stop") bad("unexpected header");
        } else {
          std::stringstream ls(line);
          std::string key, session, solved, episodes, stop;
          if (!std::getline(ls, key, ',') || !std::getline(ls, session, ',') ||
              !std::getline(ls, solved, ',') || !std::getline(ls, episodes, ',') ||
              !std::getline(ls, stop))
            bad("expected 5 comma-separated fields");
          const auto it = key_index.find(key);
          if (it == key_index.end()) bad("variant '" + key + "' is not part of this study");
          char* end = nullptr;
          const long si = std::strtol(session.c_str(), &end, 10);
          if (*end || si < 0) bad("session '" + session + "' is not an index");
          const long ep = std::strtol(episodes.c_str(), &end, 10);
          if (*end || ep < 0) bad("episodes '" + episodes + "' is not a count");
          if (solved != "0" && solved != "1") bad("solved must be 0 or 1");
          if (si < sessions) {
            auto& r = res[it->second][si];
            r.solved = solved == "1";
            r.episodes = static_cast<int>(ep);
            done[it->second][si] = 1;
          }
        }
        valid += line + "\n";
      }
    }
    if (valid.empty())
      valid = "# hemline policy study v1\n# fingerprint " + fingerprint +
              "\nvariant,session,solved,episodes,stop\n";
    std::ofstream(csv_path, std::ios::binary | std::ios::trunc) << valid;
    csv.open(csv_path, std::ios::binary | std::ios::app);
    require(static_cast<bool>(csv), "run_study: cannot write ", csv_path.string());
  }

  std::vector<std::pair<int, int>> todo;
  for (int s = 0; s < sessions; ++s)
    for (int k = 0; k < nk; ++k)
      if (!done[k][s]) todo.emplace_back(k, s);
  const long total = static_cast<long>(nk) * sessions;
  std::atomic<long> next{0}, finished{total - static_cast<long>(todo.size())};
  std::mutex mu;
  std::condition_variable cv;
  std::string pending;
  std::exception_ptr error;
  const int threads = options.threads > 0
                          ? options.threads
                          : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  auto worker = [&] {
    try {
      while (true) {
        const long t = next.fetch_add(1);
        if (t >= static_cast<long>(todo.size())) break;
        const auto [k, s] = todo[t];
        const std::uint64_t seed =
            splitmix64(fnv1a(keys[k]) ^ splitmix64(static_cast<std::uint64_t>(s)));
        const SessionResult r = run_session(geometry, *key_settings[k], seed);
        std::lock_guard lock(mu);
        res[k][s] = r;
        pending += to_message(keys[k], ",", s, ",", r.solved ? 1 : 0, ",", r.episodes, ",",
                              to_string(r.stop), "\n");
        ++finished;
      }
    } catch (...) {
      std::lock_guard lock(mu);
      if (!error) error = std::current_exception();
      next = static_cast<long>(todo.size());
    }
    cv.notify_all();
  };
  std::vector<std::thread> pool;
  for (int i = 0; i < threads; ++i) pool.emplace_back(worker);
  auto flush = [&] {
    std::string out;
    {
      std::lock_guard lock(mu);
      out.swap(pending);
    }
    if (csv.is_open() && !out.empty()) csv << out << std::flush;
  };
  while (true) {
    {
      std::unique_lock lock(mu);
      cv.wait_for(lock, std::chrono::milliseconds(500));
    }
    flush();
    if (options.progress) options.progress(finished.load(), total);
    if (finished.load() >= total || error) break;
  }
  for (auto& t : pool) t.join();
  flush();
  if (error) std::rethrow_exception(error);

  std::vector<VariantResult> out;
  for (const auto& v : variants) {
    const int k = key_index.at(v.key());
    VariantResult vr;
    vr.variant = v;
    vr.sessions = res[k];
    const int limit = v.settings.episode_limit;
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
      vr.solved_after[e] = static_cast<double>(acc) / sessions;
    }
    vr.solved_share = vr.solved_after.back();
    vr.median_episodes = median_of(solved_eps);
    out.push_back(std::move(vr));
  }
  return out;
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
