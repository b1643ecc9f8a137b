// Atomic file writing (json_detail.hpp): a temp file in the same directory,
// fsync'ed, then renamed over the target, so the target is either absent/old
// or complete.
#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#include "json_detail.hpp"

namespace sbmpc::io::detail {

void write_file_atomic(const std::filesystem::path& path, std::string_view content) {
  static std::atomic<unsigned long> counter{0};
  const std::filesystem::path dir = path.parent_path();
  std::string tmp_name(1, '.');  // (built by appends: GCC 12 -Wrestrict misfires on "." + string)
  tmp_name += path.filename().string();
  tmp_name += ".tmp-";
  tmp_name += std::to_string(::getpid());
  tmp_name += '-';
  tmp_name += std::to_string(counter.fetch_add(1));
  const std::filesystem::path tmp = dir.empty() ? std::filesystem::path(tmp_name) : dir / tmp_name;
  auto error = [&](const std::string& what, int err) {
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write '" + path.string() + "': " + what + ": " + std::strerror(err));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    throw std::runtime_error("cannot write '" + path.string() + "': " + std::strerror(err));
  }
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      error("write", err);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    error("fsync", err);
  }
  if (::close(fd) != 0) error("close", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) error("rename", errno);
}

}  // namespace sbmpc::io::detail
