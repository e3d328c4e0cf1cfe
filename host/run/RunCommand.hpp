#pragma once
/// \file RunCommand.hpp
/// `gavel run`: configuration, backend dispatch, preparation, loading, run file, resume.
#include "host/run/Progress.hpp"
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <string>
#include <vector>

namespace gavel::host {

struct RunOptions {
  std::string target;            ///< preset name or TOML file (new runs)
  std::string out;               ///< run file (default: <preset or file stem>.h5)
  std::vector<std::string> sets; ///< --set key=value
  double until_strain = 0.0;     ///< --until-strain (when until_strain_given)
  bool until_strain_given = false;
  std::string resume; ///< --resume run.h5
  bool overwrite = false;
  bool quiet = false;
  /// --progress-interval: seconds between progress lines when stderr is not a terminal [s]
  double progress_interval = 30.0;
  std::int64_t stop_at_step = -1; ///< --stop-at-step: checkpoint and stop there
  /// --max-wall-time [s] from `start`; infinity: none
  double max_wall_time = std::numeric_limits<double>::infinity();
  /// when the command started (the process, for the gavel executable)
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  /// Receives the run's progress (preparation and loading, with quiet too) at most every
  /// on_progress_interval seconds; called on the thread of runCommand between steps, so it
  /// may call requestRunStop. Empty: none (the gavel executable). It must not throw.
  std::function<void(const ProgressReport&)> on_progress;
  double on_progress_interval = 0.5; ///< [s]
  /// Where the progress lines and messages go (nullptr: stderr); a grouped sample's own log.
  std::FILE* log = nullptr;
  /// One sample of a group (app/Group.hpp): the group installs the stop signals' handlers and
  /// clears a stop once for all its samples, so that this run does neither.
  bool grouped = false;
};

/// Exit status of a run stopped with a checkpoint because --max-wall-time ran out (sysexits.h's
/// EX_TEMPFAIL: not finished, resumable; a job chain resumes on it and stops on anything else).
constexpr int kExitOutOfWallTime = 75;

/// Returns the process exit status: 0 done (or stopped at --stop-at-step), kExitOutOfWallTime
/// stopped at --max-wall-time after a checkpoint; 128 + the signal number when SIGINT (130),
/// SIGTERM (143) or SIGHUP (129) stopped it (after a checkpoint while loading). Errors throw
/// gavel::Error.
int runCommand(const RunOptions& options);

/// Stops the runCommand in progress as the signal `signal` (e.g. SIGINT) would: loading
/// checkpoints at its next safe point and runCommand returns 128 + signal; preparation (not
/// checkpointed) stops at once. For on_progress (the Python package's KeyboardInterrupt).
void requestRunStop(int signal);

class Config;

/// The run file of a new run without --out: "<preset>.h5" for a preset, "<stem>.h5" for a
/// TOML file (its name without folder and extension).
std::string defaultOutput(const Config& config, const std::string& target);

/// The Kokkos execution spaces compiled in, e.g. "serial openmp".
std::string availableBackends();

} // namespace gavel::host
