// gavel-synthetic-run: writes a synthetic run file (analysis/synthetic/SyntheticRun.hpp) for
// tests, benchmarks and trying out `gavel analyze` and `gavel plot` without a simulation.
#include "analysis/synthetic/SyntheticRun.hpp"

#include <CLI/CLI.hpp>

#include <iostream>
#include <optional>

int main(int argc, char** argv) {
  CLI::App app{"Write a synthetic gavel run file with known avalanche statistics"};
  std::string out, sample;
  std::optional<std::size_t> events, driving_rows, stride;
  std::optional<std::uint64_t> seed;
  std::optional<double> particles, confining_stress, kappa, gamma, theta, mean_interval;
  app.add_option("out", out, "run file to write")->required();
  app.add_option("--sample", sample,
                 "analogue of a sample of the paper's Tables I-II (D20kSc5 ... D5kFc7)");
  app.add_option("--events", events, "number of avalanches");
  app.add_option("--seed", seed, "random seed");
  app.add_option("--particles", particles, "N");
  app.add_option("--confining-stress", confining_stress, "sigma_x [N/m]");
  app.add_option("--kappa", kappa, "exponent of Delta U~");
  app.add_option("--gamma", gamma, "exponent of <K~|Delta U~>");
  app.add_option("--theta", theta, "Weibull renewal exponent of the interevent strains");
  app.add_option("--mean-interval", mean_interval, "<Delta eps_y> (default: 0.05 / events)");
  app.add_option("--driving-rows", driving_rows, "time-series rows between two events");
  app.add_option("--timeseries-stride", stride, "time-series rows only around every k-th event");
  CLI11_PARSE(app, argc, argv);
  try {
    gavel::analysis::SyntheticRunSpec spec = sample.empty()
                                                 ? gavel::analysis::SyntheticRunSpec{}
                                                 : gavel::analysis::syntheticPreset(sample);
    if (events) {
      spec.events = *events;
      spec.mean_interval = 0.05 / static_cast<double>(*events);
    }
    if (seed) spec.seed = *seed;
    if (particles) spec.particles = *particles;
    if (confining_stress) spec.confining_stress = *confining_stress;
    if (kappa) spec.kappa = *kappa;
    if (gamma) spec.gamma = *gamma;
    if (theta) spec.theta = *theta;
    if (mean_interval) spec.mean_interval = *mean_interval;
    if (driving_rows) spec.driving_rows_per_event = *driving_rows;
    if (stride) spec.timeseries_event_stride = *stride;
    gavel::analysis::writeSyntheticRun(out, spec);
  } catch (const std::exception& error) {
    std::cerr << "gavel-synthetic-run: " << error.what() << "\n";
    return 1;
  }
  return 0;
}
