#pragma once
/// \file FileLock.hpp
/// Advisory whole-file locks (flock(2)) that keep two gavel processes from writing one run file,
/// or one reading it while another writes it. A writer (`gavel run`, `gavel run --resume`,
/// `gavel analyze --store run`) holds an exclusive lock on the run file for its whole life; a
/// reader (`gavel info`, `gavel export`, `gavel analyze`, `gavel plot`) holds a shared one while
/// it reads. Locks are taken without waiting: a conflict throws gavel::Error at once.
///
/// The lock belongs to the file (its inode), not to its name, so a file written under a
/// temporary name and renamed keeps its lock. The kernel drops the lock when the process ends,
/// however it ends (SIGKILL included), so a killed run leaves no stale lock behind. HDF5's own
/// locking (1.10.7+) is switched off in core/Hdf5.cpp: it would conflict with these locks
/// inside one process; h5py and other HDF5 tools still use it, and flock(2) is what it uses, so
/// they too are refused while a run writes (and a run is refused while they hold a file open).
#include <string>

namespace gavel {

class FileLock {
public:
  enum class Mode { Shared, Exclusive };

  FileLock() = default;
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;
  FileLock(FileLock&& other) noexcept;
  FileLock& operator=(FileLock&& other) noexcept;
  ~FileLock();

  /// Locks an existing file (create = false) or creates it empty first (create = true, which
  /// never truncates an existing file). `who` starts the error message ("gavel run --resume").
  static FileLock acquire(const std::string& path, Mode mode, const std::string& who,
                          bool create = false);
  /// Whether another process holds a lock that conflicts with `mode` (false when the file does
  /// not exist or cannot be opened).
  static bool heldElsewhere(const std::string& path, Mode mode);

  bool held() const { return _fd >= 0; }
  void release();

private:
  explicit FileLock(int fd)
      : _fd(fd) {}
  int _fd = -1;
};

} // namespace gavel
