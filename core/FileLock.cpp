#include "core/FileLock.hpp"
#include "core/Error.hpp"

#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace gavel {

FileLock::FileLock(FileLock&& other) noexcept
    : _fd(other._fd) {
  other._fd = -1;
}

FileLock& FileLock::operator=(FileLock&& other) noexcept {
  if (this != &other) {
    release();
    _fd = other._fd;
    other._fd = -1;
  }
  return *this;
}

FileLock::~FileLock() {
  release();
}

void FileLock::release() {
  if (_fd >= 0) ::close(_fd); // closing the last descriptor of the open file drops the lock
  _fd = -1;
}

FileLock FileLock::acquire(const std::string& path, Mode mode, const std::string& who,
                           bool create) {
  const int flags = (create ? O_RDWR | O_CREAT : O_RDONLY) | O_CLOEXEC;
  const int fd = ::open(path.c_str(), flags, 0644);
  if (fd < 0)
    throw Error(who + ": cannot open " + path + " to lock it (" + std::strerror(errno) + ")");
  FileLock lock(fd);
  int status;
  do {
    status = ::flock(fd, (mode == Mode::Exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB);
  } while (status != 0 && errno == EINTR);
  if (status != 0) {
    if (errno == EWOULDBLOCK)
      throw Error(who + ": " + path +
                  (mode == Mode::Exclusive
                       ? " is in use by another process (a gavel run writing it, or a reader "
                         "such as gavel info, gavel analyze or h5py); it was not touched, try "
                         "again when that process has ended"
                       : " is being written by another process (a gavel run); it was not read, "
                         "try again when the run has stopped"));
    throw Error(who + ": cannot lock " + path + " (" + std::strerror(errno) + ")");
  }
  return lock;
}

bool FileLock::heldElsewhere(const std::string& path, Mode mode) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  FileLock lock(fd);
  return ::flock(fd, (mode == Mode::Exclusive ? LOCK_EX : LOCK_SH) | LOCK_NB) != 0 &&
         errno == EWOULDBLOCK;
}

} // namespace gavel
