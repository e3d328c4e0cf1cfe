#pragma once
/// \file DurableCopy.hpp
/// Whole-file copies that a kill or a power loss cannot leave half done where it matters. A run
/// file's backup (host/run/RunFile.hpp, `<file>.bak`) is made with copyFileDurably after each
/// checkpoint; a resume after an unclean end restores the file from it with restoreFileDurably.
#include <string>

namespace gavel {

/// Copies `from` to `to`: written as `to.partial`, synced to the disk (fsync), renamed to `to`,
/// and the folder synced, so that `to` is at every moment either its old content or the whole
/// copy. Throws gavel::Error naming the file and the system's reason (a full disk, say); then
/// `to.partial` is removed and `to` is as it was.
void copyFileDurably(const std::string& from, const std::string& to);

/// Writes the content of `from` over the file `to` in place (the same inode, so that a lock
/// held on it stays), then syncs it. Not atomic: a kill in the middle leaves `to` partly
/// written, so `from` must be kept until this returns. Throws gavel::Error on a failure.
void restoreFileDurably(const std::string& from, const std::string& to);

} // namespace gavel
