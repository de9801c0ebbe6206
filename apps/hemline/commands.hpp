// The hemline CLI: each verb parses its options, calls library functions, writes files / JSON.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <vector>

#include "hemline/detect/held.hpp"
#include "hemline/task/held_study.hpp"
#include "hemline/task/runner.hpp"

namespace hemline::cli {

void add_info(CLI::App& app);
void add_convert(CLI::App& app);
void add_demo(CLI::App& app);
void add_filter(CLI::App& app);
void add_model(CLI::App& app);
void add_policy(CLI::App& app);
void add_sim(CLI::App& app);
void add_detect(CLI::App& app);
void add_task(CLI::App& app);
void add_policy_study(CLI::App& policy);
void add_policy_cap(CLI::App& policy);
void add_merge(CLI::App& app);
void add_head(CLI::App& app);

// What each study verb writes and prints from its trials once they have run; the verb and
// `hemline merge` (its shards joined) both call it, so that a merged study's files are those of
// one run. Each returns the number of trials that failed with an error, or its summary.

/// `task held`, one garment: prints its summary line.
task::HeldSummary report_held_garment(const std::string& garment, const task::StudyRun& run);
/// `task held`: OUT/{results.json, table.md} of the garments' summaries, and the table printed.
void report_held(const std::filesystem::path& out, const std::vector<task::HeldSummary>& s);
/// `detect study`: DIR/{results.json, table.md}, and the table printed.
int report_spread(const std::filesystem::path& dir, const task::StudyRun& run);
/// `head study`: DIR/{results.json, table.md, figure_6_4.{svg,png}}, and the table printed.
int report_head(const std::filesystem::path& dir, const task::StudyRun& run);
/// `sim cap --episodes`: DIR/{episodes.csv, summary.json}; returns summary.json's object.
std::string report_cap(const std::filesystem::path& dir, std::uint64_t seed, int episodes,
                       const task::StudyRun& run);
/// `policy study`: figures, curves.csv, sessions.csv, study.json and the findings printed, from
/// the record's report (reading, panels, phi_init, half_width) and the sessions.
void report_policy(const std::filesystem::path& dir, const task::StudyRecord& record,
                   const task::StudyRun& run);

/// Summary of any file hemline reads (PCD, PLY, OBJ, PNG/JPEG, camera JSON, sequence directory).
/// @throws InvalidArgument if the file cannot be read or its type is unknown.
nlohmann::json summarize_path(const std::filesystem::path& path);
/// Human-readable text of a summary.
std::string summary_text(const nlohmann::json& s);

/// The held-up detector's options that `detect held` and `task held` share (edges, length test,
/// ranking, facing, 3-D output, extra edge settings). Each one left out keeps the caller's
/// setting: the detector's defaults there, the garment's trial settings here.
struct HeldDetectorFlags {
  std::optional<int> normal_range, angle_range, close_gaps, depth_radius;
  std::optional<double> threshold, jump_factor, length_tolerance, length_weight, min_facing;
  /// "R/T" or "R/T/J" each (normal range px / cosine threshold / jump factor), "none" = none
  std::optional<std::vector<std::string>> extra_edges;
  /// Registers --normal-range … --extra-edges on `cmd`, the help showing `shown`'s values as the
  /// defaults (nullptr: "the trial's").
  void add(CLI::App* cmd, const detect::HeldOptions* shown);
  /// Sets the given ones on `o` (extra edge settings on top of the resulting edges).
  /// @throws InvalidArgument for a malformed --extra-edges setting.
  void apply(detect::HeldOptions& o) const;
};

/// The shared data directory: $HEMLINE_SHARED_DATA, else the build's default (../shared/data
/// beside the source tree). Empty if neither exists.
std::filesystem::path shared_data_dir();

/// A JSON file a study wrote (a kept trial or scene on --resume).
/// @throws InvalidArgument naming the file if it cannot be read or is not JSON.
nlohmann::json read_json_file(const std::filesystem::path& file);

/// Writes an 8-bit BGR picture as PNG (encoded in memory, written atomically: io/output.hpp).
/// @throws InvalidArgument naming the path.
void write_png(const std::filesystem::path& path, const cv::Mat& bgr);

/// A study verb's progress line per trial: "[done/total] " + describe(result JSON) + " (kept)",
/// the time so far and the ETA; a trial that threw: "[done/total] <noun> i: ERROR what".
std::function<void(const task::StudyProgress&)> progress_printer(
    const std::string& noun, std::function<std::string(const nlohmann::json&)> describe);

/// `--set KEY=VALUE` as a JSON object for a settings override: "a.b=0.3" → {"a": {"b": 0.3}}
/// (VALUE as JSON, else as a string). @throws InvalidArgument for a malformed option.
std::string set_option_json(const std::string& kv);

}  // namespace hemline::cli
