#pragma once
/// \file Ensemble.hpp
/// `gavel run TARGET --replicas N` (or `--seeds LIST`): an ensemble of independent samples of
/// one configuration that differ only in run.seed, each in its own run file
/// DIR/<stem>-seed<NNNN>.h5 (stem: the preset's name or the TOML file's stem, NNNN the seed
/// with at least four digits), its progress log beside it (.log), and the ensemble's list in
/// DIR/ensemble.toml, so that `gavel run --resume DIR` continues every sample that has not
/// reached its end.
///
/// Each sample is one `gavel run` child process of this executable, started with the same
/// arguments that a single run of that seed takes (`gavel run TARGET --set run.seed=S --out
/// FILE`, or `gavel run --resume FILE`), so a replica's run file is the single run's, bit for
/// bit on the same backend (the creation time apart). Processes rather than threads by default:
/// a sample that crashes cannot take the others with it. With --group G, G samples share one
/// child (`gavel run-group`, app/Group.hpp), one host thread each, taking turns on the host and
/// advanced by one kernel launch per batch (host/SampleGroup.hpp); sample k of a group reports
/// on descriptor 3 + k and ends with an "end STATUS" line there. At most --jobs processes run
/// at once; on a GPU they share the card (through CUDA MPS when its daemon runs). A child ends
/// with its parent: it gets SIGTERM, and checkpoints, when the ensemble's process dies, however
/// it dies.
#include "host/run/RunCommand.hpp"
#include <cstdint>
#include <string>
#include <vector>

namespace gavel::app {

/// The most samples of one group (--group): each has its own progress descriptor in the child.
constexpr std::int64_t kMaxGroupSize = 512;

struct EnsembleOptions {
  /// target, --set, --until-strain, --max-wall-time, --overwrite, --quiet,
  /// --progress-interval and the start time, as for a single run
  host::RunOptions run;
  std::string directory;     ///< --out DIR (new ensemble) or --resume DIR
  bool resume = false;       ///< continue the ensemble in `directory`
  std::int64_t replicas = 0; ///< --replicas; 0: not given
  std::string seeds;         ///< --seeds; empty: not given
  int jobs = 0;              ///< --jobs: processes running at once; 0: the machine's cores
  /// --group: samples per process, one kernel launch per batch for all of them (app/Group.hpp);
  /// 0: not given (a new ensemble: 1; a resumed one: its manifest's)
  int group = 0;
};

/// A child's progress line on its descriptor: "STEP STRAIN AVALANCHES FRACTION STAGE", which the
/// ensemble's process reads (one owner of the format, for `gavel run --progress-fd` and the
/// samples of `gavel run-group`).
void writeProgressLine(int fd, const host::ProgressReport& r);

/// A grouped sample's last line there: "end STATUS", its exit status (app/Group.hpp).
void writeEndLine(int fd, int status);

/// "1-4,7,10-12" -> {1, 2, 3, 4, 7, 10, 11, 12}: ascending ranges and single seeds, each >= 0,
/// no seed twice. Throws gavel::Error naming --seeds, the text and the form expected.
std::vector<std::int64_t> parseSeeds(const std::string& text);

/// Whether `path` is an ensemble's folder (it holds ensemble.toml).
bool isEnsembleDirectory(const std::string& path);

/// The run file of one sample of an ensemble: DIR/<stem>-seed<NNNN>.h5.
std::string ensembleRunPath(const std::string& directory, const std::string& stem,
                            std::int64_t seed);

/// Runs (or resumes) the ensemble. Returns the exit status: 0 when every sample reached its
/// stop, 1 when any failed (each failure is reported with its seed; the others go on), 75 when
/// the wall time ran out first (host::kExitOutOfWallTime), 128 + the signal when one stopped it
/// (every running sample checkpoints). `child_argv0` is this executable (/proc/self/exe).
int runEnsemble(const EnsembleOptions& options);

} // namespace gavel::app
