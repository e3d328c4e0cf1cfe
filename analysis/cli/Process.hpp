#pragma once
/// \file Process.hpp
/// Running a helper program (the plotting script's Python) without a shell, so that file names
/// need no quoting.
#include <string>
#include <vector>

namespace gavel::analysis::detail {

/// Runs argv[0] (looked up on PATH when it has no '/') with the arguments and waits for it.
/// Returns its exit status, 128 + the signal when it was killed, or -1 when it could not start.
/// quiet = true sends its stdout and stderr to /dev/null.
int runProcess(const std::vector<std::string>& argv, bool quiet = false);

} // namespace gavel::analysis::detail
