#include "hemline/task/policy_study.hpp"

#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "hemline/core/error.hpp"

namespace hemline::task {
using nlohmann::json;

std::vector<policy::VariantResult> run_policy_study(
    const std::vector<policy::StudyVariant>& variants, const policy::ToyGeometry& geometry,
    const PolicyStudyOptions& o) {
  require(o.sessions >= 1, "run_policy_study: sessions = ", o.sessions, " must be >= 1");
  require(!variants.empty(), "run_policy_study: no variants");
  policy::validate(geometry);
  // Unique keys (a setting that appears in several panels runs once).
  std::vector<const policy::StudyVariant*> unique;
  std::map<std::string, int> index;
  json keys = json::array();
  for (const auto& v : variants) {
    policy::validate(v.settings);
    if (index.emplace(v.key(), static_cast<int>(unique.size())).second) {
      unique.push_back(&v);
      keys.push_back(v.key());
    }
  }
  const int nk = static_cast<int>(unique.size());
  Study study;
  study.name = "policy figure 6.8";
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
  const StudyRun run = run_study(study, o.run);
  require(run.errors() == 0, "run_policy_study: ", run.errors(),
          " sessions failed; the first: ", [&] {
            for (const auto& t : run.trials)
              if (!t.ok()) return t.error;
            return std::string();
          }());
  std::vector<std::vector<policy::SessionResult>> res(static_cast<std::size_t>(nk));
  for (const TrialRecord& t : run.trials) {
    const json j = json::parse(t.result);
    policy::SessionResult r;
    r.solved = j.at("solved").get<bool>();
    r.episodes = j.at("episodes").get<int>();
    r.stop = policy::parse_stop_reason(j.at("stop").get<std::string>());
    res[static_cast<std::size_t>(t.index % nk)].push_back(r);
  }
  std::vector<policy::VariantResult> out;
  for (const auto& v : variants)
    out.push_back(policy::summarize_variant(v, res[index.at(v.key())]));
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
