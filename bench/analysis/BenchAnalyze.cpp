// gavel-bench-analysis: times `gavel analyze` on a synthetic catalog of 1e6 events (goal:
// at most 10 s on 2 cores). Writes the run file once (analysis/synthetic/SyntheticRun.hpp), then
// runs the real command line as a user would, and prints the wall-clock time.
#include "analysis/cli/Process.hpp"
#include "analysis/synthetic/SyntheticRun.hpp"

#include <CLI/CLI.hpp>

#include <sched.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>

int main(int argc, char** argv) {
  CLI::App app{"Time gavel analyze on a synthetic catalog of many events"};
  std::string cli, file = "bench_analysis_1e6.h5";
  std::size_t events = 1000000;
  double limit = 10.0;
  bool regenerate = false;
  app.add_option("--cli", cli, "the gavel-analysis (or gavel) executable")->required();
  app.add_option("--file", file, "synthetic run file (written when absent)")->capture_default_str();
  app.add_option("--events", events, "avalanches in the catalog")->capture_default_str();
  app.add_option("--limit", limit, "seconds allowed; a slower run exits 1")->capture_default_str();
  app.add_flag("--regenerate", regenerate, "write the run file even if it exists");
  CLI11_PARSE(app, argc, argv);

  using clock = std::chrono::steady_clock;
  if (regenerate || !std::filesystem::exists(file)) {
    gavel::analysis::SyntheticRunSpec spec;
    spec.events = events;
    spec.seed = 2024;
    spec.mean_interval = 0.05 / static_cast<double>(events);
    spec.driving_rows_per_event = 1;
    spec.timeseries_event_stride = 10; // a 3e5-row time series next to the 1e6-row catalog
    const auto start = clock::now();
    gavel::analysis::writeSyntheticRun(file, spec);
    std::printf("wrote %s (%zu events) in %.2f s\n", file.c_str(), events,
                std::chrono::duration<double>(clock::now() - start).count());
  }
  cpu_set_t cores;
  CPU_ZERO(&cores);
  const int usable = sched_getaffinity(0, sizeof cores, &cores) == 0 ? CPU_COUNT(&cores) : -1;
  const std::string report = file + ".report.json";
  const auto start = clock::now();
  const int status = gavel::analysis::detail::runProcess(
      {cli, "analyze", file, "--format", "json", "--out", report, "--store", "run"});
  const double seconds = std::chrono::duration<double>(clock::now() - start).count();
  std::printf("gavel analyze on %zu events: %.2f s wall (limit %.0f s, %d usable cores), exit %d\n",
              events, seconds, limit, usable, status);
  if (status != 0) {
    std::cerr << "gavel-bench-analysis: the analysis exited " << status << "\n";
    return 1;
  }
  return seconds <= limit ? 0 : 1;
}
