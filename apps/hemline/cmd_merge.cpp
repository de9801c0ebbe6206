// hemline merge: joins the output directories of one study's shards (each run with --shard K/N)
// into the directory one run of the whole study would have written — its record and journal
// (task::merge_shards, task::write_study), its figures, and the tables, CSV and JSON the study's
// verb writes from its trials (the same report_* functions).
#include <iostream>
#include <map>
#include <set>

#include "commands.hpp"
#include "hemline/core/error.hpp"
#include "hemline/io/json.hpp"
#include "hemline/io/output.hpp"

namespace hemline::cli {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kRecord = "settings.json";

std::string read_bytes(const fs::path& p) {
  return io::strict::read_text_file(p, "figure");
}

/// Copies every file under IN/figures of each shard into OUT/figures. Shards write the figures
/// of their own trials, so two shards never write one name — unless they are not of one study:
/// the same name with other contents is an error.
void merge_figures(const std::vector<fs::path>& dirs, const fs::path& out) {
  std::map<fs::path, fs::path> from;  // relative path -> the shard it came from
  for (const auto& d : dirs) {
    const fs::path src = d / "figures";
    if (!fs::is_directory(src)) continue;
    for (const auto& e : fs::recursive_directory_iterator(src)) {
      if (!e.is_regular_file()) continue;
      const fs::path rel = fs::relative(e.path(), src);
      const std::string bytes = read_bytes(e.path());
      const auto [it, fresh] = from.emplace(rel, d);
      if (!fresh) {
        require(read_bytes(it->second / "figures" / rel) == bytes, "merge: figures/", rel.string(),
                " differs between ", it->second.string(), " and ", d.string());
        continue;
      }
      fs::create_directories((out / "figures" / rel).parent_path());
      io::write_file_atomic(out / "figures" / rel, bytes);
    }
  }
}

/// Merges one study's shards into `out` and writes its verb's outputs; returns the trials that
/// failed with an error. Held-up garments are returned through `held`.
int merge_one(const std::vector<fs::path>& dirs, const fs::path& out,
              std::vector<task::HeldSummary>* held) {
  const task::MergedStudy m = task::merge_shards(dirs);
  fs::create_directories(out);
  task::write_study(out, m.record, m.run);
  merge_figures(dirs, out);
  if (m.beyond > 0)
    std::cerr << "hemline: merge: " << m.beyond << " kept trials lie beyond the study's "
              << m.record.trials << " (an earlier, longer run); left out as one run would\n";
  const std::string& name = m.record.name;
  std::cout << "merged " << dirs.size() << " shards of '" << name << "' (" << m.record.trials
            << " trials) into " << out.string() << "\n";
  if (name.rfind("held ", 0) == 0) {
    require(held != nullptr, "merge: '", name,
            "' is a task held garment: give the task's output directories (OUT, holding "
            "OUT/<garment>/), not the garment's");
    const task::HeldSummary s = report_held_garment(name.substr(5), m.run);
    held->push_back(s);
    return s.errors;
  }
  require(held == nullptr, "merge: '", name, "' found in a garment directory of task held");
  if (name == "spread") return report_spread(out, m.run);
  if (name == "head fit") return report_head(out, m.run);
  if (name == "cap") {
    const json settings = json::parse(m.record.settings);
    require(settings.contains("seed") && settings["seed"].is_number_unsigned(),
            (dirs[0] / kRecord).string(), ": the cap study's settings have no 'seed'");
    const json s =
        json::parse(report_cap(out, settings["seed"].get<std::uint64_t>(), m.record.trials, m.run));
    std::cout << s.dump() << "\n";
    return s.at("errors").get<int>();
  }
  if (name == "policy figure 6.8") {
    report_policy(out, m.record, m.run);
    return m.run.errors();
  }
  fail("merge: ", (dirs[0] / kRecord).string(), ": no report for the study '", name,
       "' (its trials were merged into ", out.string(), ")");
}

void run_merge(const fs::path& out, const std::vector<fs::path>& inputs) {
  require(!inputs.empty(), "merge: give the shards' output directories");
  for (const auto& in : inputs) {
    require(fs::is_directory(in), "merge: ", in.string(), ": not a directory");
    require(!fs::exists(out) || !fs::equivalent(in, out), "merge: --out ", out.string(),
            " is the shard ", in.string(), "; merge into another directory");
  }
  // A study directory holds settings.json; task held's holds one per garment.
  const bool flat = fs::exists(inputs[0] / kRecord);
  int errors = 0;
  if (flat) {
    for (const auto& in : inputs)
      require(fs::exists(in / kRecord), "merge: ", in.string(), " has no ", kRecord, " but ",
              inputs[0].string(), " has: not shards of one study");
    errors = merge_one(inputs, out, nullptr);
  } else {
    auto garments = [](const fs::path& d) {
      std::set<std::string> g;
      for (const auto& e : fs::directory_iterator(d))
        if (e.is_directory() && fs::exists(e.path() / kRecord))
          g.insert(e.path().filename().string());
      return g;
    };
    const std::set<std::string> g0 = garments(inputs[0]);
    require(!g0.empty(), "merge: ", inputs[0].string(), " holds no study (no ", kRecord,
            ", nor <garment>/", kRecord, ")");
    for (const auto& in : inputs) {
      const std::set<std::string> g = garments(in);
      auto names = [](const std::set<std::string>& s) {
        std::string t;
        for (const auto& x : s) t += (t.empty() ? "" : ", ") + x;
        return t;
      };
      require(g == g0, "merge: ", inputs[0].string(), " holds the garments ", names(g0), " but ",
              in.string(), " holds ", names(g), ": not shards of one study");
    }
    std::vector<task::HeldSummary> summaries;
    for (const std::string& garment : g0) {  // task held runs them in the order given: sorted here
      std::vector<fs::path> dirs;
      for (const auto& in : inputs) dirs.push_back(in / garment);
      errors += merge_one(dirs, out / garment, &summaries);
    }
    report_held(out, summaries);
  }
  require(errors == 0, errors, " trials failed with an error (their records are in ", out.string(),
          "); the summaries leave them out");
}

}  // namespace

void add_merge(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "merge",
      "Join the output directories of one study's shards (--shard K/N) into the files of one run");
  auto out = std::make_shared<std::string>();
  auto inputs = std::make_shared<std::vector<std::string>>();
  cmd->add_option("--out", *out, "Directory of the merged study")->required();
  cmd->add_option("shards", *inputs, "The shards' output directories (their --out)")->required();
  cmd->callback([out, inputs] {
    std::vector<fs::path> dirs(inputs->begin(), inputs->end());
    run_merge(*out, dirs);
  });
}

}  // namespace hemline::cli
