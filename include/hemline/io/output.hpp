// How hemline writes files: every output is replaced atomically and checked, and a failed write
// destroys nothing.
//
// write_file_atomic writes to a temporary file in the target's directory (".NAME.tmp-PID-N",
// created exclusively), checks every write, fsyncs it, renames it over the target and fsyncs the
// directory; on any failure the temporary is removed, the target is left as it was, and an
// InvalidArgument names the path and the system's reason (e.g. "No space left on device"). A
// target that exists but is not a regular file (a device node, a pipe, a directory) or is a
// symbolic link is refused, never replaced. The directory must exist.
//
// AppendFile is a journal: records appended with one write each, fsynced, every write checked;
// a torn last record (an interrupted run) is cut off by truncate() before appending again.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>

namespace hemline::io {

/// @throws InvalidArgument naming `path` (see above).
void write_file_atomic(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_file_atomic(const std::filesystem::path& path, std::string_view text);

/// Refuses (InvalidArgument naming the path) an existing target that is not a regular file or is
/// a symbolic link, and a missing parent directory: the checks write_file_atomic makes first, for
/// writers that must check before they start (e.g. before any input is replaced).
void check_output_path(const std::filesystem::path& path);

/// An input file that must be a regular file (not a pipe, device or directory).
/// @throws InvalidArgument naming the path.
void check_input_file(const std::filesystem::path& path);

class AppendFile {
 public:
  /// Opens (creates) `path` for appending. @throws InvalidArgument naming the path.
  explicit AppendFile(const std::filesystem::path& path);
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  /// Appends and fsyncs. @throws InvalidArgument naming the path and the reason.
  void append(std::string_view text);
  /// Cuts the file to `size` bytes (e.g. after its last complete record).
  void truncate(std::uintmax_t size);
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace hemline::io
