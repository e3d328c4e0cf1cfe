// gavel: the command line. `gavel run`, `gavel presets`, `gavel info`, `gavel export`, and the
// analysis commands `gavel analyze` and `gavel plot` (analysis/cli).
#include "analysis/cli/Commands.hpp"
#include "app/Ensemble.hpp"
#include "app/Group.hpp"
#include "app/Inspect.hpp"
#include "core/Error.hpp"
#include "core/Hdf5.hpp"
#include "host/config/Config.hpp"
#include "host/run/RunCommand.hpp"
#include <CLI/CLI.hpp>
#include <Kokkos_Core.hpp>
#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fcntl.h>
#include <iostream>

#include "host/GavelVersion.hpp"

namespace {

/// Runs a command body, turning gavel::Error into a message and exit status 1.
template <class F>
void guarded(F&& body) {
  try {
    const int status = body();
    if (status != 0) throw CLI::RuntimeError(status);
  } catch (const gavel::Error& e) {
    std::cerr << e.what() << "\n";
    throw CLI::RuntimeError(1);
  }
}

/// The options of one run, for `gavel run` and for each sample of `gavel run-group`.
void addRunOptions(CLI::App* cmd, gavel::host::RunOptions& run) {
  cmd->add_option("target", run.target, "a preset name (see `gavel presets`) or a TOML file");
  cmd->add_option("--out,-o", run.out,
                  "run file to write (default: <preset or file stem>.h5); for an ensemble, "
                  "its folder");
  cmd->add_option("--set", run.sets,
                  "override a configuration key: --set loading.strain_rate=1e-8 (repeatable)");
  cmd->add_option(
      "--until-strain", run.until_strain,
      "checkpoint and stop when eps_y reaches this strain; a later --resume continues to "
      "loading.until_strain (raised to this strain when it lies beyond)");
  cmd->add_option("--resume", run.resume,
                  "continue the run in this file from its checkpoint, or every sample of the "
                  "ensemble in this folder");
  cmd->add_option("--stop-at-step", run.stop_at_step,
                  "checkpoint and stop once this loading step is done (chained runs, tests)");
  cmd->add_option("--max-wall-time", run.max_wall_time,
                  "seconds of wall time for this command: loading checkpoints and stops before "
                  "they run out (exit status 75; continue with --resume); preparation is not "
                  "checkpointed and fails if they run out during it");
  cmd->add_flag("--overwrite", run.overwrite, "replace an existing run file");
  cmd->add_flag("--quiet,-q", run.quiet, "no progress output (for scripts)");
  cmd->add_option("--progress-interval", run.progress_interval,
                  "seconds between progress lines when stderr is not a terminal (a log file, a "
                  "batch job); each line: stage, step, strain, avalanches, steps/s, time left")
      ->capture_default_str();
}

} // namespace

int main(int argc, char** argv) {
  // --max-wall-time counts from here: Kokkos' initialisation is part of the command's time
  const auto process_start = std::chrono::steady_clock::now();
  CLI::App app{"gavel: DEM simulation and analysis of quasistatic avalanches in granular media"};
  app.set_version_flag("--version", std::string("gavel ") + GAVEL_VERSION);
  app.require_subcommand(1);

  gavel::host::RunOptions run;
  run.start = process_start;
  auto* run_cmd = app.add_subcommand(
      "run",
      "prepare a sample and load it biaxially (kinetic-energy-gated driving), writing a run file");
  addRunOptions(run_cmd, run);
  gavel::app::EnsembleOptions ensemble;
  run_cmd->add_option("--replicas", ensemble.replicas,
                      "run an ensemble of this many independent samples (seeds run.seed, "
                      "run.seed + 1, ...), one run file each in the --out folder "
                      "(default <preset or file stem>-ensemble): <stem>-seed<NNNN>.h5");
  run_cmd->add_option("--seeds", ensemble.seeds,
                      "run an ensemble of these seeds, e.g. 1-64 or 1,3,5-9 (with or instead "
                      "of --replicas)");
  run_cmd->add_option("--jobs,-j", ensemble.jobs,
                      "ensembles: samples running at once (default: one per core; on a GPU they "
                      "share the card)");
  run_cmd->add_option(
      "--group", ensemble.group,
      "ensembles: samples per process, advanced by one kernel launch per batch, one team each "
      "(run.step_kernel=resident; default 1: a process each)");
  int progress_fd = -1;
  run_cmd
      ->add_option("--progress-fd", progress_fd,
                   "write one progress line a second to this file descriptor (an ensemble's "
                   "children report to it)")
      ->group(""); // internal: not in --help
  run_cmd->callback([&]() {
    run.until_strain_given = run_cmd->count("--until-strain") > 0;
    if (run.target.empty() == run.resume.empty())
      throw CLI::ValidationError("gavel run", "give either a preset/TOML target or --resume FILE");
    if (!run.resume.empty() && !run.out.empty())
      throw CLI::ValidationError(
          "gavel run",
          "--out cannot be combined with --resume (the run continues in its own file)");
    const bool is_ensemble = run_cmd->count("--replicas") > 0 || run_cmd->count("--seeds") > 0 ||
                             (!run.resume.empty() && gavel::app::isEnsembleDirectory(run.resume));
    if (is_ensemble) {
      if (run_cmd->count("--stop-at-step") > 0)
        throw CLI::ValidationError("gavel run", "--stop-at-step is for single runs, not ensembles");
      if (run_cmd->count("--group") > 0 && ensemble.group < 1)
        throw CLI::ValidationError("gavel run",
                                   "--group = " + std::to_string(ensemble.group) +
                                       " is not a number of samples per process; expected 1 to " +
                                       std::to_string(gavel::app::kMaxGroupSize));
      if (run_cmd->count("--replicas") > 0 && ensemble.replicas < 1)
        throw CLI::ValidationError("gavel run",
                                   "--replicas = " + std::to_string(ensemble.replicas) +
                                       " is not a number of samples; expected >= 1");
      ensemble.run = run;
      ensemble.resume = !run.resume.empty();
      ensemble.directory = ensemble.resume ? run.resume : run.out;
      guarded([&]() { return gavel::app::runEnsemble(ensemble); });
      return;
    }
    if (run_cmd->count("--jobs") > 0)
      throw CLI::ValidationError("gavel run", "--jobs is for ensembles (--replicas or --seeds)");
    if (run_cmd->count("--group") > 0)
      throw CLI::ValidationError("gavel run", "--group is for ensembles (--replicas or --seeds)");
    if (progress_fd >= 0) {
      if (fcntl(progress_fd, F_GETFD) < 0)
        throw CLI::ValidationError("gavel run", "--progress-fd = " + std::to_string(progress_fd) +
                                                    " is not an open file descriptor");
      std::signal(SIGPIPE, SIG_IGN); // the reader gone: the writes fail, the run goes on
      run.on_progress_interval = 1.0;
      run.on_progress = [progress_fd](const gavel::host::ProgressReport& r) {
        gavel::app::writeProgressLine(progress_fd, r);
      };
    }
    guarded([&]() {
      // Kokkos takes its thread count from OMP_NUM_THREADS; binding stays off unless asked for
      setenv("OMP_PROC_BIND", "false", 0);
      Kokkos::ScopeGuard kokkos;
      return gavel::host::runCommand(run);
    });
  });

  // internal: the process of one group of an ensemble's samples (app/Group.hpp); its
  // arguments are the samples' `gavel run` arguments, separated by --next, each with its own
  // --progress-fd and --log
  auto* group_cmd = app.add_subcommand(
      "run-group", "several samples in one process (started by gavel run --group)");
  group_cmd->group("");
  group_cmd->prefix_command();
  std::vector<gavel::app::GroupMember> members;
  group_cmd->callback([&]() {
    std::vector<std::vector<std::string>> segments(1);
    for (const auto& a : group_cmd->remaining()) {
      if (a == "--next")
        segments.emplace_back();
      else
        segments.back().push_back(a);
    }
    for (auto& segment : segments) {
      gavel::app::GroupMember m;
      m.run.start = process_start;
      CLI::App one{"gavel run-group: one sample"};
      addRunOptions(&one, m.run);
      one.add_option("--progress-fd", m.progress_fd, "its progress lines");
      one.add_option("--log", m.log, "its messages (appended)");
      std::reverse(segment.begin(), segment.end());
      one.parse(segment);
      m.run.until_strain_given = one.count("--until-strain") > 0;
      if (m.run.target.empty() == m.run.resume.empty())
        throw CLI::ValidationError("gavel run-group",
                                   "each sample needs a preset/TOML target or --resume FILE");
      if (m.progress_fd >= 0 && fcntl(m.progress_fd, F_GETFD) < 0)
        throw CLI::ValidationError("gavel run-group",
                                   "--progress-fd = " + std::to_string(m.progress_fd) +
                                       " is not an open file descriptor");
      members.push_back(std::move(m));
    }
    guarded([&]() {
      setenv("OMP_PROC_BIND", "false", 0);
      Kokkos::ScopeGuard kokkos;
      return gavel::app::runGroup(members);
    });
  });

  auto* presets_cmd = app.add_subcommand(
      "presets", "list the built-in presets (the paper's Table I samples, demo, ci)");
  presets_cmd->callback([&]() { std::cout << gavel::host::formatPresetTable(); });

  std::string info_file;
  auto* info_cmd = app.add_subcommand(
      "info", "describe a run file: sample, loading, catalog, checkpoint, energy balance");
  info_cmd->add_option("file", info_file, "run file")->required();
  info_cmd->callback([&]() {
    guarded([&]() {
      gavel::app::printRunInfo(info_file);
      return 0;
    });
  });

  std::string export_file, export_format = "lammps-data", export_from = "checkpoint", export_out;
  std::int64_t export_timeseries_rows = 20000;
  auto* export_cmd = app.add_subcommand(
      "export", "write a state or every snapshot of a run file for LAMMPS, OVITO or ParaView, "
                "or its reduced catalog file");
  export_cmd->add_option("file", export_file, "run file")->required();
  export_cmd
      ->add_option("--format", export_format,
                   "lammps-data (atom_style sphere, 2D, with an input deck <stem>.in), "
                   "lammps-dump (LAMMPS text dump), xyz (extended XYZ, OVITO), vtu (ParaView: "
                   "disks as points, contacts as lines with their forces); atom IDs are gavel "
                   "global IDs + 1 in all; or catalog (a reduced run file for gavel "
                   "analyze/plot: attributes, /config, /sample, /catalog, a thinned /timeseries)")
      ->capture_default_str();
  export_cmd
      ->add_option("--timeseries-rows", export_timeseries_rows,
                   "catalog format: keep every k-th /timeseries row, k chosen so that at most this "
                   "many remain")
      ->capture_default_str();
  export_cmd
      ->add_option("--from", export_from,
                   "checkpoint (latest state), sample (after preparation) or snapshot:K")
      ->capture_default_str();
  bool export_all_snapshots = false;
  export_cmd->add_flag("--all-snapshots", export_all_snapshots,
                       "every snapshot as a trajectory: with --format xyz one multi-frame .xyz, "
                       "lammps-dump one multi-frame .dump, vtu a ParaView .pvd with one .vtu per "
                       "snapshot; without --format both the .xyz and the .dump");
  export_cmd->add_option("--out,-o", export_out,
                         "output file (default: <file stem>.data, .dump, .xyz, .vtu, .pvd or "
                         "-catalog.h5); with --all-snapshots and no --format the stem of the "
                         ".xyz and .dump files");
  bool export_overwrite = false;
  export_cmd->add_flag("--overwrite", export_overwrite, "replace an existing output file");
  export_cmd->callback([&]() {
    guarded([&]() {
      const auto extension = [](std::string const& format) -> std::string {
        return format == "xyz"           ? ".xyz"
               : format == "catalog"     ? "-catalog.h5"
               : format == "lammps-dump" ? ".dump"
               : format == "vtu"         ? ".vtu"
                                         : ".data";
      };
      const std::string file_stem = export_file.substr(0, export_file.find_last_of('.'));
      if (export_all_snapshots) {
        if (export_cmd->count("--from") > 0)
          throw gavel::Error("gavel export: --from " + export_from +
                             " and --all-snapshots exclude each other (--all-snapshots writes "
                             "every snapshot)");
        std::vector<gavel::app::SnapshotExport> outputs;
        if (export_cmd->count("--format") == 0) {
          std::string stem = export_out.empty() ? file_stem : export_out;
          for (char const* ext : {".xyz", ".dump"}) {
            const std::string e(ext);
            if (stem.size() > e.size() && stem.compare(stem.size() - e.size(), e.size(), e) == 0)
              stem.resize(stem.size() - e.size());
          }
          outputs = {{"xyz", stem + ".xyz"}, {"lammps-dump", stem + ".dump"}};
        } else {
          outputs = {{export_format, !export_out.empty() ? export_out
                                     : export_format == "vtu"
                                         ? file_stem + ".pvd"
                                         : file_stem + extension(export_format)}};
        }
        const auto written = gavel::app::exportSnapshots(export_file, outputs, export_overwrite);
        std::cout << "gavel export: wrote";
        for (std::size_t i = 0; i < written.size(); ++i)
          std::cout << (i == 0 ? " " : ", ") << written[i];
        std::cout << "\n";
        return 0;
      }
      const std::string out =
          export_out.empty() ? file_stem + extension(export_format) : export_out;
      if (export_format == "catalog")
        gavel::app::exportReducedRun(export_file, out, export_timeseries_rows, export_overwrite);
      else
        gavel::app::exportRun(export_file, export_format, export_from, out, export_overwrite);
      std::cout << "gavel export: wrote " << out;
      if (export_format == "lammps-data")
        std::cout << " and its input deck " << gavel::app::lammpsDeckPath(out);
      std::cout << "\n";
      return 0;
    });
  });

  gavel::analysis::addCommands(app);
  int status = 0;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    status = app.exit(e);
  }
  // after a failed write HDF5 cannot close the file, and its exit handler would crash on it
  return gavel::hdf5::exitStatus(status);
}
