#pragma once
/// \file Commands.hpp
/// The `gavel analyze` and `gavel plot` subcommands (docs/analysis.md).
///
/// Exit status: 0 when everything was computed; 1 when some statistic of some run could not be
/// computed (the rest of the report is still written) or the results could not be stored; 2 when
/// no run file could be read or the output could not be written; 3 when the plotting script
/// failed. A non-zero status leaves the callback as CLI::RuntimeError(status), which CLI11_PARSE
/// (or `catch (const CLI::ParseError& e) { return app.exit(e); }`) turns into the return value of
/// main without printing anything more.
namespace CLI {
class App;
}

namespace gavel::analysis {

/// Registers the subcommands `analyze` and `plot` on `app`.
void addCommands(CLI::App& app);

} // namespace gavel::analysis
