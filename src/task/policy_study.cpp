#include "hemline/task/policy_study.hpp"

#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hemline/core/error.hpp"

namespace hemline::task {
using nlohmann::json;

namespace {

/// The unique variants (a setting in several panels runs once), and each key's position.
struct UniqueVariants {
  std::vector<const policy::StudyVariant*> list;
  std::map<std::string, int> index;
  explicit UniqueVariants(const std::vector<policy::StudyVariant>& variants) {
    for (const auto& v : variants)
      if (index.emplace(v.key(), static_cast<int>(list.size())).second) list.push_back(&v);
  }
};

}  // namespace

std::vector<policy::VariantResult> run_policy_study(
    const std::vector<policy::StudyVariant>& variants, const policy::ToyGeometry& geometry,
    const PolicyStudyOptions& o) {
  require(o.sessions >= 1, "run_policy_study: sessions = ", o.sessions, " must be >= 1");
  require(!variants.empty(), "run_policy_study: no variants");
  policy::validate(geometry);
  for (const auto& v : variants) policy::validate(v.settings);
  const UniqueVariants u(variants);
  const std::vector<const policy::StudyVariant*>& unique = u.list;
  json keys = json::array();
  for (const auto* v : unique) keys.push_back(v->key());
  const int nk = static_cast<int>(unique.size());
  Study study;
  study.name = "policy figure 6.8";
  study.report = o.report;
  study.settings = json{{"geometry", policy::to_text(geometry)}, {"variants", keys}}.dump();
  for (int s = 0; s < o.sessions; ++s)
    for (int k = 0; k < nk; ++k) study.seeds.push_back(policy::session_seed(*unique[k], s));
  study.run = [&](int t, std::uint64_t seed) {
    const policy::StudyVariant& v = *unique[static_cast<std::size_t>(t % nk)];
    const policy::SessionResult r = policy::run_session(geometry, v.settings, seed);
    return json{{"variant", v.key()},
                {"session", t / nk},
                {"solved", r.solved},
                {"episodes", r.episodes},
                {"stop", policy::to_string(r.stop)}}
        .dump();
  };
  return policy_results(variants, run_study(study, o.run), o.run.shard.count > 1);
}

std::vector<policy::VariantResult> policy_results(const std::vector<policy::StudyVariant>& variants,
                                                  const StudyRun& run, bool partial) {
  const UniqueVariants u(variants);
  const int nk = static_cast<int>(u.list.size());
  require(nk > 0, "policy_results: no variants");
  require(run.errors() == 0, "policy study: ", run.errors(), " sessions failed; the first: ", [&] {
    for (const auto& t : run.trials)
      if (!t.ok()) return t.error;
    return std::string();
  }());
  std::vector<std::vector<policy::SessionResult>> res(static_cast<std::size_t>(nk));
  for (const TrialRecord& t : run.trials) {
    const policy::StudyVariant& v = *u.list[static_cast<std::size_t>(t.index % nk)];
    const json j = json::parse(t.result);
    require(j.contains("variant") && j["variant"] == v.key() && j.contains("solved") &&
                j.contains("episodes") && j.contains("stop"),
            "policy study: trial ", t.index, " is not a session of the variant ", v.key());
    policy::SessionResult r;
    r.solved = j.at("solved").get<bool>();
    r.episodes = j.at("episodes").get<int>();
    r.stop = policy::parse_stop_reason(j.at("stop").get<std::string>());
    res[static_cast<std::size_t>(t.index % nk)].push_back(r);
  }
  std::vector<policy::VariantResult> out;
  for (const auto& v : variants) {
    auto& sessions = res[static_cast<std::size_t>(u.index.at(v.key()))];
    if (partial && sessions.empty()) continue;
    out.push_back(policy::summarize_variant(v, sessions));
  }
  return out;
}

std::string sessions_csv(const std::vector<policy::VariantResult>& results) {
  std::ostringstream out;
  out << "variant,session,solved,episodes,stop\n";
  std::map<std::string, bool> done;
  for (const auto& r : results) {
    if (done[r.variant.key()]) continue;
    done[r.variant.key()] = true;
    for (std::size_t s = 0; s < r.sessions.size(); ++s)
      out << r.variant.key() << "," << s << "," << (r.sessions[s].solved ? 1 : 0) << ","
          << r.sessions[s].episodes << "," << policy::to_string(r.sessions[s].stop) << "\n";
  }
  return out.str();
}

}  // namespace hemline::task
