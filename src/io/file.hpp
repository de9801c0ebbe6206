// Internal file helpers of hemline::io.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hemline::io::detail {

/// Whole file as bytes. @throws InvalidArgument naming the path if it cannot be read.
std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path);

/// A read-only memory map of a whole file (pre-faulted with MAP_POPULATE): no copy of the bytes,
/// and no page faults per page on first access. Falls back to reading into memory where mmap fails.
class MappedFile {
 public:
  /// @throws InvalidArgument naming the path if it cannot be opened.
  explicit MappedFile(const std::filesystem::path& path);
  ~MappedFile();
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::span<const std::uint8_t> bytes() const { return {data_, size_}; }

 private:
  const std::uint8_t* data_ = nullptr;
  std::size_t size_ = 0;
  bool mapped_ = false;
  std::vector<std::uint8_t> fallback_;
};
std::string read_text(const std::filesystem::path& path);
/// Writes atomically and checked (io::write_file_atomic).
void write_bytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes);
void write_text(const std::filesystem::path& path, const std::string& text);

/// The blank-separated (spaces, tabs) tokens of one line.
std::vector<std::string_view> split_blanks(std::string_view line);

/// Appends the shortest round-trip decimal text of v ("nan", "inf", "-inf" for non-finite).
void append_number(std::string& out, float v);
void append_number(std::string& out, double v);

}  // namespace hemline::io::detail
