#include "file.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <memory>
#include <system_error>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include "hemline/core/error.hpp"
#include "hemline/io/output.hpp"

namespace hemline::io::detail {

namespace {
struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;
}  // namespace

std::vector<std::uint8_t> read_bytes(const std::filesystem::path& path) {
  check_input_file(path);  // a pipe or device would block or never end
  File f(std::fopen(path.c_str(), "rb"));
  require(f != nullptr, path.string(), ": cannot open for reading (",
          std::error_code(errno, std::generic_category()).message(), ")");
  std::vector<std::uint8_t> bytes;
  if (std::fseek(f.get(), 0, SEEK_END) == 0) {
    const long n = std::ftell(f.get());
    if (n > 0) bytes.reserve(static_cast<std::size_t>(n));
    std::fseek(f.get(), 0, SEEK_SET);
  }
  std::uint8_t buf[1 << 16];
  std::size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, f.get())) > 0)
    bytes.insert(bytes.end(), buf, buf + got);
  require(std::ferror(f.get()) == 0, path.string(), ": read error");
  return bytes;
}

MappedFile::MappedFile(const std::filesystem::path& path) {
  check_input_file(path);  // a pipe or device would block or never end
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  require(fd >= 0, path.string(), ": cannot open for reading (",
          std::error_code(errno, std::generic_category()).message(), ")");
  struct stat st {};
  if (::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
    void* p = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ,
                     MAP_PRIVATE | MAP_POPULATE, fd, 0);
    if (p != MAP_FAILED) {
      data_ = static_cast<const std::uint8_t*>(p);
      size_ = static_cast<std::size_t>(st.st_size);
      mapped_ = true;
    }
  }
  ::close(fd);
  if (!mapped_) {
    fallback_ = read_bytes(path);
    data_ = fallback_.data();
    size_ = fallback_.size();
  }
}

MappedFile::~MappedFile() {
  if (mapped_) ::munmap(const_cast<std::uint8_t*>(data_), size_);
}

std::vector<std::string_view> split_blanks(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < line.size() && line[j] != ' ' && line[j] != '\t') ++j;
    if (j > i) out.push_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string read_text(const std::filesystem::path& path) {
  auto b = read_bytes(path);
  return std::string(b.begin(), b.end());
}

void write_bytes(const std::filesystem::path& path, std::span<const std::uint8_t> bytes) {
  write_file_atomic(path, bytes);
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  write_bytes(path, std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

template <class T>
static void append_impl(std::string& out, T v) {
  if (std::isnan(v)) {
    out += "nan";
    return;
  }
  if (std::isinf(v)) {
    out += v > 0 ? "inf" : "-inf";
    return;
  }
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}
void append_number(std::string& out, float v) {
  append_impl(out, v);
}
void append_number(std::string& out, double v) {
  append_impl(out, v);
}

}  // namespace hemline::io::detail
