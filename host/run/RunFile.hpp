#pragma once
/// \file RunFile.hpp
/// The HDF5 run file of docs/format.md, written as the run goes (its tables are those of
/// core/RunFileSchema.hpp): rows are buffered and
/// appended to extendible columns at every flush, so a killed run leaves a readable file whose
/// groups hold the rows of the last flush; the complete state goes to /checkpoint in two
/// alternating slots, the valid one named by the attribute /checkpoint:current, so a crash
/// while a checkpoint is written leaves the previous one intact.
///
/// A new run is written under `<path>.partial` and renamed to `<path>` at its first checkpoint,
/// so that an existing file given with --overwrite is replaced only by a run that got that far.
/// The writer holds an exclusive FileLock on the file (and on the file it replaces) for its
/// whole life.
#include "core/FileLock.hpp"
#include "core/Hdf5.hpp"
#include "core/RunFileSchema.hpp"
#include "host/System.hpp"
#include "host/run/Checkpoint.hpp"
#include "host/run/Rows.hpp"
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace gavel::host {

/// Root attributes (docs/format.md section 2).
struct RunIdentity {
  std::string gavel_version, git_commit, created, backend, preset;
  std::int64_t seed = 0;
};

/// /sample: the prepared sample (after compaction, normalisation and equilibration).
struct SampleRecord {
  std::vector<double> radius;   ///< by global ID [m]
  std::vector<double> position; ///< by global ID, N x 2 [m]
  std::int64_t particles = 0;
  double porosity0 = 0, friction_compaction = 0, width0 = 0, height0 = 0, mean_mass = 0;
  double confining_stress = 0; ///< sigma_x target [N/m]
  double strain_rate = 0;      ///< [1/s]
  double rate_parameter = 0;   ///< S = strain_rate sqrt(<m>/k_n) [1]
  double timestep = 0;         ///< [s]
  double coordination0 = 0, coordination_mechanical0 = 0, anisotropy0 = 0, rigidity_ratio0 = 0;
  double preparation_steps = 0;
  std::int64_t velocity_resets = 0; ///< velocity resets of the preparation's settling rule
  std::vector<double> calibration_friction, calibration_porosity; ///< calibration trials
  double wall_position[4] = {0, 0, 0, 0}; ///< left, right, bottom, top after preparation [m]
  double porosity_target = 0;             ///< sample.porosity [1]
  double porosity_tolerance = 0;          ///< preparation.calibration_tolerance [1]
  /// Empty, or the warning that the preparation missed porosity_target by more than the
  /// tolerance (also /sample attribute `warning`, printed by the run and by `gavel info`).
  std::string porosity_warning;
};

class RunFile {
public:
  /// Creates a new run file (under `<path>.partial`, see above); refuses to replace an existing
  /// one unless overwrite, a folder, and a file another process has open.
  static RunFile create(const std::string& path, bool overwrite, const RunIdentity& identity,
                        const std::string& config_toml);
  /// Opens a run file to continue it from its checkpoint (locks it, checks it is a gavel run
  /// file with a checkpoint). Writes nothing, except when `<path>.bak` exists: the process
  /// that wrote the file did not close it (a kill, a power loss, an error), and HDF5 may
  /// have left it half written, so the file is first restored from that copy of it at its
  /// last checkpoint (restoredFromBackup()).
  static RunFile openForResume(const std::string& path);
  /// `<path>.bak`: the copy of the run file that each checkpoint leaves beside it while the run
  /// runs (removed when the file is closed cleanly).
  static std::string backupPath(const std::string& path) { return path + ".bak"; }
  /// Whether openForResume restored the file from its backup.
  bool restoredFromBackup() const { return _restored; }

  RunFile(RunFile&& other) noexcept;
  RunFile& operator=(RunFile&&) = delete;
  /// A file still under its temporary name (no checkpoint yet) is removed.
  ~RunFile();

  const std::string& path() const { return _path; }
  std::string configToml() const;

  void writeSample(const SampleRecord& sample);

  void appendTimeseries(const TimeseriesRow& row) { _timeseries.push_back(row); }
  void appendCatalog(const CatalogRow& row) { _catalog.push_back(row); }
  /// Trace of avalanche k: created at the onset with the buffered rows, extended until resume.
  void beginTrace(std::int64_t avalanche, const std::vector<TraceRow>& before);
  void appendTrace(const TraceRow& row) { _trace.push_back(row); }
  void endTrace();
  bool traceOpen() const { return _open_trace >= 0; }
  /// Particle state at a strain of the snapshot schedule (docs/format.md section 8): disks by
  /// global ID, the walls, the step, eps_y and the schedule's strain it stands for (target_strain),
  /// and the contacts of touchingPairs().
  void writeSnapshot(std::int64_t k, double strain_y, double target_strain, std::int64_t step,
                     const HostParticles& p, const SystemState& state);
  /// eps_y of /snapshots/<k> (attribute strain_y); throws gavel::Error when it is missing.
  double snapshotStrain(std::int64_t k) const;

  /// Appends buffered rows to the file and flushes it to disk.
  void flush();
  /// Flushes, then writes the checkpoint into the spare slot and makes it current.
  void writeCheckpoint(const Checkpoint& c);
  /// readValidCheckpoint on this file; the next checkpoint goes into the other slot.
  Checkpoint readCheckpoint(const Config& config, std::vector<std::string>* skipped);
  /// Step of the last checkpoint written or read (-1: none).
  std::int64_t checkpointStep() const { return _checkpoint_step; }
  /// After a failed write: the file is left as it is (no flush when it is closed).
  void markFailed() { _failed = true; }
  /// Whether the file still has its temporary name (no checkpoint written yet).
  bool isPartial() const { return !_partial.empty(); }
  bool hasCheckpoint() const;
  /// The physics keys written with every checkpoint (physicsToml of the run's configuration).
  void setPhysics(std::string physics_toml) { _physics = std::move(physics_toml); }
  /// Renames `<path>.partial` to `<path>`: done by the first writeCheckpoint, or, for a run
  /// that replaces an existing file, by the first one after loading steps or the one of a
  /// requested stop before them (BiaxialRun::run). Nothing when already renamed.
  void promote();
  /// Shrinks every group to the lengths recorded in the checkpoint (rows written after it).
  void truncateTo(const DriverState& d);

  /// Run summary attributes on the root (energy balance, servo error, counts).
  void writeSummary(const std::string& name, double value);
  void writeSummary(const std::string& name, std::int64_t value);

  hdf5::File& file() { return _file; }

private:
  RunFile(hdf5::File file, std::string path, FileLock lock)
      : _file(std::move(file))
      , _path(std::move(path))
      , _lock(std::move(lock)) {}
  void createColumns();
  void flushTrace();
  /// After a checkpoint under the final name: the file as flushed, copied to `<path>.bak`
  /// (written as `<path>.bak.partial`, synced, renamed).
  void writeBackup();

  hdf5::File _file;
  std::string _path;
  std::vector<TimeseriesRow> _timeseries;
  std::vector<CatalogRow> _catalog;
  std::vector<TraceRow> _trace;
  std::int64_t _open_trace = -1;
  FileLock _lock;          ///< exclusive, on the file written
  FileLock _replaced_lock; ///< exclusive, on the file a new run replaces at its first checkpoint
  std::string _partial;    ///< the temporary name while the file has no checkpoint
  std::string _physics;
  std::string _current;               ///< slot of the checkpoint in use ("" = as the file says)
  std::int64_t _checkpoint_step = -1; ///< step of the checkpoint in use
  bool _failed = false;               ///< a write failed: nothing more is written
  bool _restored = false;             ///< openForResume restored the file from its backup
};

/// The disk-disk contacts of a state, from its neighbour rows: each touching pair once.
struct ContactList {
  std::vector<std::int64_t> pairs;      ///< per contact (lower global ID, higher global ID)
  std::vector<double> overlap;          ///< delta = r_a + r_b - |x_b - x_a| > 0 [m]
  std::vector<double> tangential_force; ///< stored F_t on the lower-ID disk along t = z x n [N]
};
/// The pairs of `state`'s neighbour rows whose disks overlap at the positions of `p` (the
/// state's particles in the same memory order), in row order of the lower-ID disk. Their
/// normal force is F_n = k_n delta (kernels/ContactLaw.hpp); F_t is the stored tangential
/// spring of the pair after the last step.
ContactList touchingPairs(const HostParticles& p, const SystemState& state);

} // namespace gavel::host
