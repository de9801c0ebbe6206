// One runner for every study: trials in parallel, a settings record and a journal for resuming,
// shards, progress with an ETA, and trials that fail without ending the study.
//
// A study is a list of trials (trial k has seed seeds[k]) and a function that runs one and
// returns its result as a JSON object; a trial's result depends only on the settings and its
// seed, never on the thread, the shard or the order it ran in, so that a study run in one
// process, in shards on several machines and merged (merge_shards), or on a cluster gives the
// same records. In `dir` the runner keeps
//   settings.json   {"study": NAME, "settings": {...every setting by name...}, "report": {...}
//                   (optional: what shapes the outputs but not the trials), "trials": n,
//                   "seeds": fnv1a of the seed list (16 hex digits), "shard": "K/N"}
//   trials.jsonl    one line per finished trial, appended and fsynced as it finishes:
//                   {"trial": k, "seed": s, "result": {...}} or {"trial": k, "seed": s,
//                   "error": "what it threw"}; rewritten in trial order when the run ends
// A new run replaces both. With `resume` it keeps the journal's results and runs only the
// missing trials (and those that threw), after checking that the kept ones belong to this study:
// the same name and settings (else an error naming the first setting that differs), the same
// seed per trial, no trial twice. A torn last line (a run interrupted mid-write) is cut off and
// run again; any other damaged line is refused (naming file and line). Kept trials beyond this
// run's count stay in the journal but are not returned. A run holds an exclusive lock (flock) on
// `dir` while it runs: a second run into the same directory is refused, not interleaved.
//
// A trial that throws is recorded with its message and the study goes on; infrastructure
// failures (a journal that cannot be written) stop the study and throw in the calling thread.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace hemline::task {

struct TrialRecord {
  int index = -1;
  std::uint64_t seed = 0;
  bool kept = false;   ///< taken from the journal of an earlier run
  std::string error;   ///< what the trial threw (then no result)
  std::string result;  ///< the trial's JSON object
  bool ok() const { return error.empty(); }
};

/// Which trials a run does: those whose index i has i % count == index (1 of 1: all).
struct Shard {
  int index = 0, count = 1;
  /// "K/N" with 1 ≤ K ≤ N (1-based, as written on the command line).
  /// @throws InvalidArgument naming the text.
  static Shard parse(const std::string& text);
  bool contains(int trial) const { return trial % count == index; }
};

struct StudyProgress {
  int done = 0;    ///< trials of this run finished (kept ones included)
  int total = 0;   ///< trials of this run
  int kept = 0;    ///< of done, taken from the journal
  int errors = 0;  ///< of done, trials that threw
  double elapsed_s = 0;
  double eta_s = -1;                  ///< −1 while unknown
  const TrialRecord* last = nullptr;  ///< the trial just finished
};

struct StudyOptions {
  std::filesystem::path dir;  ///< settings.json and trials.jsonl; empty = keep nothing
  int threads = 2;            ///< ≥ 1
  bool resume = false;
  Shard shard;
  /// Called from the calling thread after each trial finished (kept ones first).
  std::function<void(const StudyProgress&)> progress;
};

struct Study {
  std::string name;      ///< e.g. "held knit_cap": kept in the settings record
  std::string settings;  ///< JSON object with every setting by name
  std::vector<std::uint64_t> seeds;
  /// Runs trial `index` with `seed`; returns its JSON object. Called from worker threads.
  std::function<std::string(int index, std::uint64_t seed)> run;
  /// Optional: checks a kept trial's result on --resume (throws what is wrong with it); a kept
  /// result it rejects makes the resume an error naming the journal and the trial.
  std::function<void(const std::string& result)> check_kept;
  /// Optional JSON object: the inputs that shape the study's outputs (tables, figures) but not
  /// its trials, kept in the record so that merged shards are reported as one run.
  std::string report;
};

struct StudyRun {
  std::vector<TrialRecord> trials;  ///< this run's (its shard's), by index
  int repaired_bytes = 0;           ///< a torn last journal line that was cut off
  /// What went wrong without failing a trial (e.g. a figure that could not be written): the
  /// verb reports each and exits non-zero.
  std::vector<std::string> warnings;
  int errors() const;
};

/// @throws InvalidArgument for bad options (threads < 1, an empty study), a journal or settings
///   record that cannot be joined (see above), or a journal that cannot be written.
StudyRun run_study(const Study& study, const StudyOptions& options);

/// Reads a study directory's records (settings.json and trials.jsonl) as run_study's --resume
/// does, for merging shards. `name` and `settings` (optional, empty = any) must match.
/// @throws InvalidArgument as run_study's resume.
StudyRun read_study(const std::filesystem::path& dir, const std::string& name,
                    const std::string& settings);

/// A study directory's settings record (settings.json).
struct StudyRecord {
  std::string name;
  std::string settings;  ///< JSON object
  std::string report;    ///< JSON object, or empty
  int trials = 0;        ///< the study's trial count
  std::string seeds;     ///< fnv1a of the seed list (study_seeds_hash)
  Shard shard;           ///< the trials the directory holds
};
/// @throws InvalidArgument naming the file if it is missing, not JSON, or not a complete record
///   (a record written before shards were recorded is refused: run the study again).
StudyRecord read_record(const std::filesystem::path& dir);
/// 16 hex digits of FNV-1a over the seeds in decimal, comma-separated.
std::string study_seeds_hash(const std::vector<std::uint64_t>& seeds);

struct MergedStudy {
  StudyRecord record;  ///< of the whole study (shard 1/1)
  StudyRun run;        ///< every trial of the study, by index (errors included)
  /// Kept trials whose index lies beyond the study's count (an earlier, larger run resumed with
  /// fewer trials): left out, and counted here so that the caller says so.
  int beyond = 0;
};
/// Joins the directories of one study's shards (written by run_study with --shard K/N).
/// @throws InvalidArgument naming the directories when they are not shards of one study (name,
///   settings — the first that differs —, report, trial count, seeds or shard count differ), a
///   shard is given twice or missing, a directory holds a trial of another shard, or a shard
///   lacks some of its trials (unfinished: resume it).
MergedStudy merge_shards(const std::vector<std::filesystem::path>& dirs);

/// Writes `dir`/{settings.json, trials.jsonl} as a run of the whole study in one process would
/// (record with shard 1/1, journal in trial order) into the existing directory `dir`.
/// @throws InvalidArgument if a write fails.
void write_study(const std::filesystem::path& dir, const StudyRecord& record, const StudyRun& run);

/// A duration for progress lines: "42 s", "3 min 05 s", "1 h 02 min".
std::string format_duration(double seconds);

}  // namespace hemline::task
