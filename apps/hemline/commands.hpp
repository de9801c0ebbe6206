// The hemline CLI: each verb parses its options, calls library functions, writes files / JSON.
#pragma once

#include <CLI/CLI.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "hemline/vision/depth_edges.hpp"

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

/// Summary of any file hemline reads (PCD, PLY, OBJ, PNG/JPEG, camera JSON, sequence directory).
/// @throws InvalidArgument if the file cannot be read or its type is unknown.
nlohmann::json summarize_path(const std::filesystem::path& path);
/// Human-readable text of a summary.
std::string summary_text(const nlohmann::json& s);

/// An edge setting from "R/T" or "R/T/J" (normal range in px, cosine threshold, jump factor;
/// the rest as `base`), e.g. for --extra-edges. @throws InvalidArgument naming `who` and the
/// text for anything else or an invalid setting.
vision::DepthEdgeOptions parse_edge_setting(const std::string& spec, vision::DepthEdgeOptions base,
                                            const std::string& who);

/// The shared data directory: $HEMLINE_SHARED_DATA, else the build's default (../shared/data
/// beside the source tree). Empty if neither exists.
std::filesystem::path shared_data_dir();

}  // namespace hemline::cli
