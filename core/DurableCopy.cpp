#include "core/DurableCopy.hpp"
#include "core/Error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <unistd.h>
#include <vector>

namespace gavel {

namespace {

/// Closes a descriptor when it goes out of scope.
struct Descriptor {
  int fd = -1;
  ~Descriptor() {
    if (fd >= 0) ::close(fd);
  }
};

[[noreturn]] void failWith(const std::string& what, int error) {
  throw Error("gavel: " + what + " (" + std::strerror(error) + ")");
}

/// Every byte of `in` (from its start) onto `out` (at its current offset), then fsync(out).
void copyAll(int in, int out, const std::string& what) {
  std::vector<char> buffer(std::size_t(1) << 20);
  for (;;) {
    const ssize_t got = ::read(in, buffer.data(), buffer.size());
    if (got < 0) {
      if (errno == EINTR) continue;
      failWith(what, errno);
    }
    if (got == 0) break;
    for (ssize_t done = 0; done < got;) {
      const ssize_t put = ::write(out, buffer.data() + done, static_cast<std::size_t>(got - done));
      if (put < 0) {
        if (errno == EINTR) continue;
        failWith(what, errno);
      }
      done += put;
    }
  }
  if (::fsync(out) != 0) failWith(what, errno);
}

void syncFolderOf(const std::string& path) {
  const auto folder = std::filesystem::path(path).parent_path();
  Descriptor dir{::open(folder.empty() ? "." : folder.c_str(), O_RDONLY | O_DIRECTORY)};
  if (dir.fd >= 0) ::fsync(dir.fd); // best effort: a folder that cannot be synced is not an error
}

} // namespace

void copyFileDurably(const std::string& from, const std::string& to) {
  const std::string what = "cannot copy " + from + " to " + to;
  const std::string partial = to + ".partial";
  Descriptor in{::open(from.c_str(), O_RDONLY | O_CLOEXEC)};
  if (in.fd < 0) failWith(what, errno);
  try {
    Descriptor out{::open(partial.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644)};
    if (out.fd < 0) failWith(what, errno);
    copyAll(in.fd, out.fd, what);
    if (::close(out.fd) != 0) {
      out.fd = -1;
      failWith(what, errno);
    }
    out.fd = -1;
    if (::rename(partial.c_str(), to.c_str()) != 0) failWith(what, errno);
  } catch (const Error&) {
    ::unlink(partial.c_str());
    throw;
  }
  syncFolderOf(to);
}

void restoreFileDurably(const std::string& from, const std::string& to) {
  const std::string what = "cannot restore " + to + " from " + from;
  Descriptor in{::open(from.c_str(), O_RDONLY | O_CLOEXEC)};
  if (in.fd < 0) failWith(what, errno);
  Descriptor out{::open(to.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC)};
  if (out.fd < 0) failWith(what, errno);
  copyAll(in.fd, out.fd, what);
}

} // namespace gavel
