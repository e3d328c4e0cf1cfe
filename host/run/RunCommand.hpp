#pragma once
/// \file RunCommand.hpp
/// `gavel run`: configuration, backend dispatch, preparation, loading, run file, resume.
#include <cstdint>
#include <string>
#include <vector>

namespace gavel {
namespace host {

struct RunOptions {
  std::string target;            ///< preset name or TOML file (new runs)
  std::string out;               ///< run file (default: <preset or file stem>.h5)
  std::vector<std::string> sets; ///< --set key=value
  double until_strain = -1.0;    ///< --until-strain (< 0: from the configuration)
  std::string resume;            ///< --resume run.h5
  bool overwrite = false;
  bool quiet = false;
  std::int64_t stop_at_step = -1; ///< --stop-at-step: checkpoint and stop there
};

/// Returns the process exit status: 0 done (or stopped at --stop-at-step), 130 interrupted by a
/// signal after a checkpoint. Errors throw gavel::Error.
int runCommand(RunOptions const& options);

/// The Kokkos execution spaces compiled in, e.g. "serial openmp".
std::string availableBackends();

} // namespace host
} // namespace gavel
