#include "hemline/io/output.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <system_error>

#include "hemline/core/error.hpp"

namespace hemline::io {
namespace fs = std::filesystem;

namespace {

std::string reason(int err) {
  return std::error_code(err, std::generic_category()).message();
}

// Writes all of `data` to fd; false (errno set) on failure.
bool write_all(int fd, const char* data, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, data, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return false;
    }
    if (w == 0) {
      errno = EIO;
      return false;
    }
    data += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

fs::path parent_of(const fs::path& p) {
  return p.has_parent_path() ? p.parent_path() : fs::path(".");
}

}  // namespace

void check_output_path(const fs::path& path) {
  require(!path.empty(), "output path is empty");
  struct stat st {};
  if (::lstat(path.c_str(), &st) == 0) {
    require(!S_ISLNK(st.st_mode), path.string(),
            ": is a symbolic link; hemline does not write through links (give the target's path)");
    require(S_ISREG(st.st_mode), path.string(),
            ": exists and is not a regular file (a device, pipe or directory); refusing to "
            "replace it");
  } else {
    require(errno == ENOENT, path.string(), ": cannot be examined (", reason(errno), ")");
  }
  const fs::path dir = parent_of(path);
  struct stat ds {};
  require(::stat(dir.c_str(), &ds) == 0 && S_ISDIR(ds.st_mode), path.string(), ": the directory ",
          dir.string(), " does not exist");
}

void check_input_file(const fs::path& path) {
  struct stat st {};
  require(::stat(path.c_str(), &st) == 0, path.string(), ": cannot open (", reason(errno), ")");
  require(S_ISREG(st.st_mode), path.string(),
          ": is not a regular file (a pipe, device or directory); give a file");
}

void write_file_atomic(const fs::path& path, std::span<const std::uint8_t> bytes) {
  check_output_path(path);
  static std::atomic<unsigned> counter{0};
  const fs::path dir = parent_of(path);
  // (Built by appending: GCC 12 warns falsely of overlapping copies in "." + string.)
  std::string name(1, '.');
  name += path.filename().string();
  name += ".tmp-";
  name += std::to_string(::getpid());
  name += '-';
  name += std::to_string(counter++);
  const fs::path tmp = dir / name;
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  require(fd >= 0, path.string(), ": cannot create a file in ", dir.string(), " (", reason(errno),
          ")");
  auto give_up = [&](const char* what, int err) {
    ::unlink(tmp.c_str());
    fail(path.string(), ": ", what, " failed (", reason(err), "); the file was left as it was");
  };
  if (!write_all(fd, reinterpret_cast<const char*>(bytes.data()), bytes.size())) {
    const int err = errno;
    ::close(fd);
    give_up("write", err);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    give_up("fsync", err);
  }
  if (::close(fd) != 0) give_up("close", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) give_up("rename", errno);
  // The rename is durable once the directory is synced (best effort: some filesystems refuse).
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_file_atomic(const fs::path& path, std::string_view text) {
  write_file_atomic(path,
                    std::span(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

AppendFile::AppendFile(const fs::path& path) : path_(path) {
  check_output_path(path);
  fd_ = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC, 0666);
  require(fd_ >= 0, path.string(), ": cannot open for appending (", reason(errno), ")");
}

AppendFile::~AppendFile() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendFile::append(std::string_view text) {
  if (!write_all(fd_, text.data(), text.size()))
    fail(path_.string(), ": append failed (", reason(errno), ")");
  if (::fsync(fd_) != 0) fail(path_.string(), ": fsync failed (", reason(errno), ")");
}

void AppendFile::truncate(std::uintmax_t size) {
  if (::ftruncate(fd_, static_cast<off_t>(size)) != 0)
    fail(path_.string(), ": cannot cut the torn last record (", reason(errno), ")");
}

}  // namespace hemline::io
