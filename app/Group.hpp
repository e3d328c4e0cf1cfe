#pragma once
/// \file Group.hpp
/// `gavel run-group` (internal; an ensemble started with --group starts it): several samples
/// in one process, one host thread each, their resident batches advanced by one kernel launch
/// per batch (host/SampleGroup.hpp). Each sample is the `gavel run` it would be alone (the
/// same arguments, the same run file, bit for bit on the same backend), with its messages in
/// its own log and its progress on its own file descriptor, which ends with "end STATUS": the
/// exit status its single run would have had.
#include "host/run/RunCommand.hpp"
#include <string>
#include <vector>

namespace gavel::app {

struct GroupMember {
  host::RunOptions run; ///< the sample's `gavel run` (target or --resume, --out, --set, ...)
  int progress_fd = -1; ///< its progress lines and its "end STATUS" line; -1: none
  std::string log;      ///< its messages, appended; empty: stderr
};

/// Runs the members side by side (Kokkos is initialised) until each has ended. Returns 0 when
/// every member's status is 0, else the first nonzero status in member order. A member that
/// fails does not stop the others; SIGINT, SIGTERM and SIGHUP stop all of them as they stop
/// one run (loading checkpoints).
int runGroup(std::vector<GroupMember>& members);

} // namespace gavel::app
