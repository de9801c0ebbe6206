#include "hemline/task/runner.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <exception>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <thread>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include "hemline/core/error.hpp"
#include "hemline/core/hash.hpp"
#include "hemline/io/json.hpp"
#include "hemline/io/output.hpp"

namespace hemline::task {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kSettingsFile = "settings.json";
constexpr const char* kJournalFile = "trials.jsonl";

// The first key path at which two JSON values differ ("" if equal).
std::string first_difference(const json& a, const json& b, const std::string& at = "") {
  if (a.is_object() && b.is_object()) {
    for (const auto& [k, v] : a.items()) {
      const std::string p = at.empty() ? k : at + "." + k;
      if (!b.contains(k)) return p;
      if (std::string d = first_difference(v, b[k], p); !d.empty()) return d;
    }
    for (const auto& [k, v] : b.items())
      if (!a.contains(k)) return at.empty() ? k : at + "." + k;
    return "";
  }
  return a == b ? "" : (at.empty() ? "(the whole value)" : at);
}

/// A study file's text (io::strict::read_text_file: a pipe or device is refused).
std::string read_all(const fs::path& p) {
  return io::strict::read_text_file(p, "study file");
}

json parse_object(const std::string& text, const std::string& where) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    fail(where, ": not JSON (", e.what(), ")");
  }
  require(j.is_object(), where, ": not a JSON object");
  return j;
}

std::string record_line(const TrialRecord& r) {
  json j = {{"trial", r.index}, {"seed", r.seed}};
  if (r.ok())
    j["result"] = json::parse(r.result);
  else
    j["error"] = r.error;
  return j.dump() + "\n";
}

std::string shard_text(const Shard& s) {
  return std::to_string(s.index + 1) + "/" + std::to_string(s.count);
}

std::string record_json(const StudyRecord& r) {
  json j = {{"study", r.name},
            {"settings", json::parse(r.settings)},
            {"trials", r.trials},
            {"seeds", r.seeds},
            {"shard", shard_text(r.shard)}};
  if (!r.report.empty()) j["report"] = json::parse(r.report);
  return j.dump(1) + "\n";
}

/// An exclusive advisory lock (flock) on a study directory for the length of a run, so that two
/// runs into one directory (two terminals, two cluster jobs) cannot interleave their journals.
/// The directory itself is locked: no lock file is left in it.
class DirLock {
 public:
  explicit DirLock(const fs::path& dir) {
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    require(fd_ >= 0, dir.string(), ": cannot be opened to lock it");
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      fail(dir.string(),
           ": another run is writing this study (it holds the directory's lock); "
           "wait for it to end, or give another output directory");
    }
  }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;
  ~DirLock() { ::close(fd_); }  // closing releases the lock

 private:
  int fd_ = -1;
};

/// The journal's text: one line per record, in trial order.
std::string journal_text(std::vector<TrialRecord> records) {
  std::sort(records.begin(), records.end(),
            [](const TrialRecord& a, const TrialRecord& b) { return a.index < b.index; });
  std::string out;
  for (const auto& r : records) out += record_line(r);
  return out;
}

/// The journal's records (a torn last line cut off when `repair`), checked against the record.
struct Journal {
  std::vector<TrialRecord> records;  ///< in file order
  std::uintmax_t good_size = 0;      ///< bytes up to the last complete line
  int torn_bytes = 0;
};

Journal read_journal(const fs::path& path) {
  Journal out;
  const std::string text = read_all(path);
  std::size_t pos = 0;
  int line_no = 0;
  while (pos < text.size()) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos) {  // a torn last line: an interrupted write
      out.torn_bytes = static_cast<int>(text.size() - pos);
      break;
    }
    ++line_no;
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    out.good_size = pos;
    const std::string where = to_message(path.string(), ": line ", line_no);
    const json j = parse_object(line, where);
    auto bad = [&](const std::string& why) {
      fail(where, ": ", why,
           " — the journal is damaged; mend or remove the line, or run without --resume");
    };
    if (!j.contains("trial") || !j["trial"].is_number_unsigned()) bad("no trial index");
    if (!j.contains("seed") || !j["seed"].is_number_unsigned()) bad("no seed");
    const bool has_result = j.contains("result"), has_error = j.contains("error");
    if (has_result == has_error) bad("neither a result nor an error (or both)");
    if (has_result && !j["result"].is_object()) bad("the result is not an object");
    if (has_error && !j["error"].is_string()) bad("the error is not a string");
    if (j["trial"].get<std::uint64_t>() > 100000000) bad("trial index out of range");
    TrialRecord r;
    r.index = static_cast<int>(j["trial"].get<std::uint64_t>());
    r.seed = j["seed"].get<std::uint64_t>();
    r.kept = true;
    if (has_result)
      r.result = j["result"].dump();
    else
      r.error = j["error"].get<std::string>();
    out.records.push_back(std::move(r));
  }
  return out;
}

/// Checks the settings record of `dir` against the study's.
void check_settings(const fs::path& dir, const std::string& name, const std::string& settings) {
  const fs::path file = dir / kSettingsFile;
  require(fs::exists(file), file.string(),
          ": missing, so the kept trials' settings are unknown; run without --resume");
  const json kept = parse_object(read_all(file), file.string());
  require(kept.contains("study") && kept["study"].is_string() && kept.contains("settings"),
          file.string(), ": not a hemline study record (no 'study' and 'settings')");
  require(kept["study"].get<std::string>() == name, file.string(),
          ": the kept trials are of "
          "the study '",
          kept["study"].get<std::string>(), "', not '", name, "'; use another output directory");
  if (settings.empty()) return;
  const std::string d = first_difference(kept["settings"], json::parse(settings));
  require(d.empty(), file.string(), ": the kept trials were run with another '", d,
          "' than this run's; give the same options or run without --resume");
}

/// Journal records by index; a result after an error of the same trial replaces it; two
/// results of one trial are refused.
std::map<int, TrialRecord> by_index(std::vector<TrialRecord> records, const fs::path& path) {
  std::map<int, TrialRecord> out;
  for (auto& r : records) {
    auto it = out.find(r.index);
    if (it != out.end()) {
      require(!(it->second.ok() && r.ok()), path.string(), ": trial ", r.index,
              " has two results; the journal was joined from runs that overlap");
      if (!it->second.ok()) it->second = std::move(r);
      continue;
    }
    const int i = r.index;
    out.emplace(i, std::move(r));
  }
  return out;
}

}  // namespace

Shard Shard::parse(const std::string& text) {
  const auto slash = text.find('/');
  int k = 0, n = 0;
  bool ok = slash != std::string::npos;
  if (ok) {
    try {
      std::size_t a = 0, b = 0;
      k = std::stoi(text.substr(0, slash), &a);
      n = std::stoi(text.substr(slash + 1), &b);
      ok = a == slash && b == text.size() - slash - 1;
    } catch (const std::logic_error&) {
      ok = false;
    }
  }
  require(ok, "shard '", text, "': expected K/N (e.g. 2/3: the second of three shards)");
  require(n >= 1 && k >= 1 && k <= n, "shard '", text, "': K must lie in 1 … N");
  return Shard{k - 1, n};
}

int StudyRun::errors() const {
  int e = 0;
  for (const auto& t : trials) e += !t.ok();
  return e;
}

std::string format_duration(double s) {
  char buf[64];
  if (!(s >= 0)) return "?";
  if (s < 60) {
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  } else if (s < 3600) {
    const int m = static_cast<int>(s / 60);
    std::snprintf(buf, sizeof buf, "%d min %02d s", m, static_cast<int>(s - 60 * m));
  } else {
    const int h = static_cast<int>(s / 3600);
    std::snprintf(buf, sizeof buf, "%d h %02d min", h, static_cast<int>((s - 3600 * h) / 60));
  }
  return buf;
}

std::string study_seeds_hash(const std::vector<std::uint64_t>& seeds) {
  std::string text;
  for (std::size_t i = 0; i < seeds.size(); ++i) {
    if (i) text += ',';
    text += std::to_string(seeds[i]);
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a(text)));
  return buf;
}

StudyRecord read_record(const fs::path& dir) {
  const fs::path file = dir / kSettingsFile;
  require(fs::exists(file), file.string(), ": missing (is ", dir.string(),
          " the output directory of a study?)");
  const json j = parse_object(read_all(file), file.string());
  auto need = [&](const char* key, bool ok) {
    require(ok, file.string(), ": no valid '", key,
            "' (a record written before hemline recorded shards, or not a study record); run the "
            "study again");
  };
  need("study", j.contains("study") && j["study"].is_string());
  need("settings", j.contains("settings") && j["settings"].is_object());
  need("trials", j.contains("trials") && j["trials"].is_number_unsigned());
  need("seeds", j.contains("seeds") && j["seeds"].is_string());
  need("shard", j.contains("shard") && j["shard"].is_string());
  StudyRecord r;
  r.name = j["study"].get<std::string>();
  r.settings = j["settings"].dump();
  if (j.contains("report")) {
    require(j["report"].is_object(), file.string(), ": 'report' is not an object");
    r.report = j["report"].dump();
  }
  require(j["trials"].get<std::uint64_t>() <= 100000000, file.string(), ": 'trials' out of range");
  r.trials = static_cast<int>(j["trials"].get<std::uint64_t>());
  r.seeds = j["seeds"].get<std::string>();
  try {
    r.shard = Shard::parse(j["shard"].get<std::string>());
  } catch (const std::exception& e) {
    fail(file.string(), ": ", e.what());
  }
  return r;
}

MergedStudy merge_shards(const std::vector<fs::path>& dirs) {
  require(!dirs.empty(), "merge: no study directories given");
  std::vector<StudyRecord> recs;
  for (const auto& d : dirs) recs.push_back(read_record(d));
  const StudyRecord& r0 = recs[0];
  const std::string a = dirs[0].string();
  for (std::size_t i = 1; i < dirs.size(); ++i) {
    const StudyRecord& r = recs[i];
    const std::string b = dirs[i].string();
    auto same = [&](bool ok, const std::string& what) {
      require(ok, "merge: ", a, " and ", b, " are not shards of one study: ", what);
    };
    same(r.name == r0.name, "the studies '" + r0.name + "' and '" + r.name + "'");
    const std::string d = first_difference(json::parse(r0.settings), json::parse(r.settings));
    same(d.empty(), "the setting '" + d + "' differs");
    const std::string dr =
        first_difference(r0.report.empty() ? json::object() : json::parse(r0.report),
                         r.report.empty() ? json::object() : json::parse(r.report));
    same(dr.empty(), "the report's '" + dr + "' differs");
    same(r.trials == r0.trials, to_message(r0.trials, " and ", r.trials, " trials"));
    same(r.seeds == r0.seeds, "other seeds (seed hashes " + r0.seeds + " and " + r.seeds + ")");
    same(r.shard.count == r0.shard.count, "shards of " + shard_text(r0.shard) + " and " +
                                              shard_text(r.shard) + " (another shard count)");
  }
  const int n_shards = r0.shard.count;
  std::vector<int> owner(static_cast<std::size_t>(n_shards), -1);
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    int& o = owner[static_cast<std::size_t>(recs[i].shard.index)];
    require(o < 0, "merge: shard ", shard_text(recs[i].shard),
            " is given twice: ", dirs[static_cast<std::size_t>(o < 0 ? 0 : o)].string(), " and ",
            dirs[i].string());
    o = static_cast<int>(i);
  }
  std::string missing;
  for (int k = 0; k < n_shards; ++k)
    if (owner[static_cast<std::size_t>(k)] < 0)
      missing += (missing.empty() ? "" : ", ") + shard_text(Shard{k, n_shards});
  require(missing.empty(), "merge: shard ", missing, " of the study '", r0.name,
          "' is missing (run it with --shard, or give its directory)");

  MergedStudy out;
  out.record = r0;
  out.record.shard = Shard{};
  for (std::size_t i = 0; i < dirs.size(); ++i) {
    const Shard& sh = recs[i].shard;
    StudyRun part = read_study(dirs[i], r0.name, r0.settings);
    std::vector<char> seen(static_cast<std::size_t>(r0.trials), 0);
    for (auto& t : part.trials) {
      if (t.index >= r0.trials) {
        ++out.beyond;
        continue;
      }
      require(sh.contains(t.index), "merge: ", dirs[i].string(), " (shard ", shard_text(sh),
              ") holds trial ", t.index, ", which belongs to shard ",
              shard_text(Shard{t.index % n_shards, n_shards}),
              " (was it resumed with another --shard?)");
      seen[static_cast<std::size_t>(t.index)] = 1;
      out.run.trials.push_back(std::move(t));
    }
    std::string lacking;
    int n_lacking = 0, expected = 0;
    for (int t = sh.index; t < r0.trials; t += n_shards) {
      ++expected;
      if (seen[static_cast<std::size_t>(t)]) continue;
      if (++n_lacking <= 5) lacking += (lacking.empty() ? "" : ", ") + std::to_string(t);
    }
    require(n_lacking == 0, "merge: ", dirs[i].string(), " (shard ", shard_text(sh), ") lacks ",
            n_lacking, " of its ", expected, " trials (", lacking, n_lacking > 5 ? ", …" : "",
            "): finish it with --resume");
  }
  std::sort(out.run.trials.begin(), out.run.trials.end(),
            [](const TrialRecord& x, const TrialRecord& y) { return x.index < y.index; });
  return out;
}

void write_study(const fs::path& dir, const StudyRecord& record, const StudyRun& run) {
  StudyRecord r = record;
  r.shard = Shard{};
  io::write_file_atomic(dir / kSettingsFile, record_json(r));
  io::write_file_atomic(dir / kJournalFile, journal_text(run.trials));
}

StudyRun read_study(const fs::path& dir, const std::string& name, const std::string& settings) {
  check_settings(dir, name, settings);
  const fs::path journal = dir / kJournalFile;
  require(fs::exists(journal), journal.string(), ": missing");
  Journal j = read_journal(journal);
  require(j.torn_bytes == 0, journal.string(), ": the last line is torn (", j.torn_bytes,
          " bytes; an interrupted run): resume it first");
  StudyRun out;
  for (auto& [i, r] : by_index(std::move(j.records), journal)) out.trials.push_back(std::move(r));
  return out;
}

StudyRun run_study(const Study& study, const StudyOptions& o) {
  require(o.threads >= 1, "run_study: threads = ", o.threads, " must be >= 1");
  require(!study.seeds.empty(), "run_study: the study '", study.name, "' has no trials");
  require(static_cast<bool>(study.run), "run_study: no trial function");
  require(o.shard.count >= 1 && o.shard.index >= 0 && o.shard.index < o.shard.count,
          "run_study: bad shard");
  const int n = static_cast<int>(study.seeds.size());
  const json settings = parse_object(study.settings, "run_study: the settings of " + study.name);
  StudyRun out;
  std::map<int, TrialRecord> kept;
  std::vector<TrialRecord> others;  // journal records of other shards or beyond n: kept as they are
  std::optional<DirLock> dir_lock;  // released after the journal is closed
  std::optional<io::AppendFile> journal;
  StudyRecord record;
  record.name = study.name;
  record.settings = settings.dump();
  if (!study.report.empty())
    record.report = parse_object(study.report, "run_study: the report of " + study.name).dump();
  record.trials = n;
  record.seeds = study_seeds_hash(study.seeds);
  record.shard = o.shard;
  fs::path jpath;
  if (!o.dir.empty()) {
    require(fs::is_directory(o.dir), o.dir.string(), ": not a directory");
    dir_lock.emplace(o.dir);
    jpath = o.dir / kJournalFile;
    if (o.resume && fs::exists(jpath)) {
      check_settings(o.dir, study.name, study.settings);
      Journal j = read_journal(jpath);
      for (auto& [i, r] : by_index(std::move(j.records), jpath)) {
        if (i >= n || !o.shard.contains(i)) {
          others.push_back(std::move(r));
          continue;
        }
        require(r.seed == study.seeds[static_cast<std::size_t>(i)], jpath.string(), ": trial ", i,
                " was run with seed ", r.seed, ", but this run's trial ", i, " has seed ",
                study.seeds[static_cast<std::size_t>(i)], "; resume with the same seed");
        if (!r.ok()) continue;
        if (study.check_kept) {
          try {
            study.check_kept(r.result);
          } catch (const std::exception& e) {
            fail(jpath.string(), ": the kept trial ", i, " is not a result of this study (",
                 e.what(), "); mend or remove its line, or run without --resume");
          }
        }
        kept.emplace(i, std::move(r));
      }
      io::write_file_atomic(o.dir / kSettingsFile, record_json(record));
      journal.emplace(jpath);
      if (j.torn_bytes > 0) {
        journal->truncate(j.good_size);
        out.repaired_bytes = j.torn_bytes;
      }
    } else {
      io::write_file_atomic(o.dir / kSettingsFile, record_json(record));
      io::write_file_atomic(jpath, std::string_view());
      journal.emplace(jpath);
    }
  }

  std::vector<int> todo;
  std::vector<TrialRecord> results;
  for (int i = 0; i < n; ++i) {
    if (!o.shard.contains(i)) continue;
    if (kept.count(i)) continue;
    todo.push_back(i);
  }
  const int total = static_cast<int>(todo.size() + kept.size());
  StudyProgress progress;
  progress.total = total;
  const auto t0 = std::chrono::steady_clock::now();
  auto report = [&](const TrialRecord& r) {
    ++progress.done;
    progress.kept += r.kept;
    progress.errors += !r.ok();
    progress.elapsed_s =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const int ran = progress.done - progress.kept;
    progress.eta_s = ran > 0 ? progress.elapsed_s / ran * (total - progress.done) : -1;
    progress.last = &r;
    if (o.progress) o.progress(progress);
    progress.last = nullptr;
  };
  for (auto& [i, r] : kept) {
    report(r);  // before any worker starts: an exception here leaves no thread behind
    results.push_back(std::move(r));
  }

  std::mutex mu;
  std::condition_variable cv;
  std::deque<TrialRecord> finished;
  std::atomic<std::size_t> next{0};
  std::atomic<bool> stop{false};
  int running = std::min<int>(o.threads, static_cast<int>(todo.size()));
  auto worker = [&] {
    while (!stop) {
      const std::size_t t = next.fetch_add(1);
      if (t >= todo.size()) break;
      TrialRecord r;
      r.index = todo[t];
      r.seed = study.seeds[static_cast<std::size_t>(r.index)];
      try {
        r.result = study.run(r.index, r.seed);
        parse_object(r.result, to_message(study.name, " trial ", r.index, ": the result"));
      } catch (const std::exception& e) {
        r.result.clear();
        r.error = e.what();
        if (r.error.empty()) r.error = "an exception without a message";
      } catch (...) {
        r.result.clear();
        r.error = "an exception that is not a std::exception";
      }
      std::lock_guard lock(mu);
      finished.push_back(std::move(r));
      cv.notify_all();
    }
    std::lock_guard lock(mu);
    --running;
    cv.notify_all();
  };
  std::vector<std::thread> pool;
  // Not `i < running`: a worker that finishes early decrements it while the pool starts.
  const int n_workers = running;
  for (int i = 0; i < n_workers; ++i) pool.emplace_back(worker);
  std::exception_ptr failure;
  while (true) {
    std::deque<TrialRecord> batch;
    bool all_done = false;
    {
      std::unique_lock lock(mu);
      cv.wait(lock, [&] { return !finished.empty() || running == 0; });
      batch.swap(finished);
      all_done = running == 0 && batch.empty();
    }
    if (all_done) break;
    if (failure) continue;  // draining after a journal failure
    // A journal that cannot be written, or a progress callback that throws, stops the study:
    // the workers finish their trials and are joined before the error leaves.
    try {
      std::string lines;
      for (const auto& r : batch) lines += record_line(r);
      if (journal) journal->append(lines);
      for (auto& r : batch) {
        report(r);
        results.push_back(std::move(r));
      }
    } catch (...) {
      failure = std::current_exception();
      stop = true;
    }
  }
  for (auto& th : pool) th.join();
  if (failure) std::rethrow_exception(failure);
  std::sort(results.begin(), results.end(),
            [](const TrialRecord& a, const TrialRecord& b) { return a.index < b.index; });
  if (journal) {
    // The journal in trial order, so that it does not depend on the threads or the shards.
    journal.reset();
    std::vector<TrialRecord> all = std::move(others);
    all.insert(all.end(), results.begin(), results.end());
    io::write_file_atomic(jpath, journal_text(std::move(all)));
  }
  out.trials = std::move(results);
  return out;
}

}  // namespace hemline::task
