/// \file Info.cpp
/// `gavel info`: a run file described in a few lines (sample, loading, catalog, checkpoint,
/// energy balance).
#include "app/Inspect.hpp"
#include "app/RunFileAccess.hpp"
#include "host/config/Config.hpp"
#include "host/run/RunFile.hpp"
#include <filesystem>
#include <iostream>

namespace gavel::app {

using detail::attr;
using detail::openRun;
using detail::rows;

namespace {

void printInfo(const std::string& path, bool unclosed) {
  FileLock lock;
  auto f = openRun(path, "gavel info", lock);
  std::cout << path << ": gavel run file, format version "
            << attr<std::int64_t>(f, "format_version") << ", written by gavel "
            << attr<std::string>(f, "gavel_version") << " (" << attr<std::string>(f, "git_commit")
            << ") on " << attr<std::string>(f, "created") << "\n";
  std::cout << "  preset " << attr<std::string>(f, "preset") << ", seed "
            << attr<std::int64_t>(f, "seed") << ", backend " << attr<std::string>(f, "backend")
            << "\n";
  if (f.isGroup("sample")) {
    auto s = f.openGroup("sample");
    std::cout << "  sample: N " << attr<std::int64_t>(s, "N") << ", porosity0 "
              << attr<double>(s, "porosity0") << ", mu_comp "
              << attr<double>(s, "friction_compaction") << ", box " << attr<double>(s, "width0")
              << " x " << attr<double>(s, "height0") << " m, <m> " << attr<double>(s, "mean_mass")
              << " kg, dt " << attr<double>(s, "timestep") << " s\n";
    std::cout << "  loading: sigma_x " << attr<double>(s, "confining_stress")
              << " N/m, strain rate " << attr<double>(s, "strain_rate")
              << " /s, S = " << attr<double>(s, "rate_parameter_S") << ", Z0 "
              << attr<double>(s, "coordination0") << "\n";
    if (s.hasAttribute("warning"))
      std::cout << "  warning: " << s.readAttribute<std::string>("warning") << "\n";
  } else {
    std::cout << "  sample: not prepared yet\n";
  }
  std::cout << "  timeseries: " << rows(f, format::kTimeseries, "step")
            << " rows; catalog: " << rows(f, format::kCatalog, "index") << " avalanches; traces: "
            << (f.isGroup("traces") ? f.openGroup("traces").members().size() : 0) << "; snapshots: "
            << (f.isGroup("snapshots") ? f.openGroup("snapshots").members().size() : 0) << "\n";
  std::cout << "  summary: steps " << attr<std::int64_t>(f, "steps") << ", final eps_y "
            << attr<double>(f, "final_strain_y") << ", finished "
            << attr<std::int64_t>(f, "finished") << ", energy residual / work "
            << attr<double>(f, "energy_residual_relative") << " (max "
            << attr<double>(f, "energy_residual_max_relative") << "), servo error max "
            << attr<double>(f, "servo_error_max") << " rms " << attr<double>(f, "servo_error_rms")
            << ", neighbour rebuilds " << attr<std::int64_t>(f, "neighbor_rebuilds") << "\n";
  if (f.isGroup("checkpoint") && f.openGroup("checkpoint").hasAttribute("current")) {
    // "resume with" only for a checkpoint that `gavel run --resume` accepts
    try {
      const host::Config config =
          host::Config::fromToml(f.openDataset("config/toml").readString(), path + ":/config/toml");
      std::vector<std::string> skipped;
      const host::Checkpoint c = host::readValidCheckpoint(f, path, config, &skipped);
      for (const auto& line : skipped) std::cout << "  warning: " << line << "\n";
      std::cout << "  checkpoint: " << c.slot << " at step " << c.system.control.step
                << " (resume with: gavel run --resume " << path << ")\n";
    } catch (const Error& e) {
      std::cout << "  checkpoint: not resumable: " << e.what() << "\n";
    }
  } else {
    std::cout << "  checkpoint: none (the run was stopped before its first checkpoint)\n";
  }
  if (f.hasAttribute("energy_residual_bound_exceeded") &&
      f.readAttribute<std::int64_t>("energy_residual_bound_exceeded") != 0)
    std::cout << "  warning: the energy residual left its bound of "
              << attr<double>(f, "energy_residual_bound")
              << " of the input work (max |R| / max |W| = "
              << attr<double>(f, "energy_residual_max_relative")
              << "): the energy balance does not close (docs/runs.md)\n";
  if (f.isGroup("analysis")) std::cout << "  analysis: stored (/analysis)\n";
  if (unclosed)
    std::cout << "  warning: the process that wrote this file did not close it (killed, or it "
                 "ended with an error); "
              << host::RunFile::backupPath(path)
              << " holds it as it was at its last checkpoint, and gavel run --resume " << path
              << " restores it from there\n";
}

} // namespace

void printRunInfo(const std::string& path) {
  // a backup beside the file: its writer did not close it, and the file may be half written
  // (host/run/RunFile.hpp); said, and named in an error that reading the file meets
  const std::string backup = host::RunFile::backupPath(path);
  std::error_code error;
  bool unclosed = false;
  if (std::filesystem::is_regular_file(backup, error)) {
    // while a run writes the file its backup is there too: that file is refused, as without one
    if (std::filesystem::exists(path, error))
      FileLock probe = FileLock::acquire(path, FileLock::Mode::Shared, "gavel info");
    unclosed = true;
  }
  try {
    printInfo(path, unclosed);
  } catch (const Error& e) {
    if (!unclosed) throw;
    throw Error(std::string(e.what()) + "; " + backup +
                " beside it is the file as it was at its last checkpoint (its writer did not "
                "close it): gavel run --resume " +
                path + " restores it from there");
  }
}

} // namespace gavel::app
