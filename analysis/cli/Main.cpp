// gavel-analysis: the analysis subcommands on their own (the `gavel` executable of app/ registers
// the same commands through gavel::analysis::addCommands).
#include "analysis/cli/Commands.hpp"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  CLI::App app{"gavel analysis: avalanche statistics and figures from gavel run files"};
  app.require_subcommand(1);
  gavel::analysis::addCommands(app);
  CLI11_PARSE(app, argc, argv);
  return 0;
}
