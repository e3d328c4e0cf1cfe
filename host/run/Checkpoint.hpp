#pragma once
/// \file Checkpoint.hpp
/// What a checkpoint of a run file holds (docs/format.md, /checkpoint) and how it is read back
/// for a resume: every slot checked for shapes, finite values and ranges, against the file's
/// columns and against the configuration the run continues with. The writer is RunFile
/// (host/run/RunFile.hpp), which puts the same entries into the spare slot.
#include "core/Hdf5.hpp"
#include "host/SystemState.hpp"
#include "host/run/AvalancheRecorder.hpp"
#include "host/run/Rows.hpp"
#include <cstdint>
#include <string>
#include <type_traits>
#include <vector>

namespace gavel::host {

class Config;

/// Host-side state of the run driver stored with each checkpoint.
struct DriverState {
  std::int64_t timeseries_rows = 0; ///< rows in /timeseries at the checkpoint (set by RunFile)
  std::int64_t catalog_rows = 0;    ///< (set by RunFile)
  std::int64_t snapshots = 0;       ///< snapshots written
  std::int64_t open_trace = -1; ///< trace being written at the checkpoint, -1 none (set by RunFile)
  std::int64_t open_trace_rows = 0;   ///< its rows in the file at the checkpoint (set by RunFile)
  std::int64_t last_trace_sample = 0; ///< step of the last trace sample
  double reference_height = 0, reference_width = 0, reference_area = 0; ///< h0, l_x0, V0
  double solid_area = 0;                                                ///< sum pi r^2 [m^2]
  double elastic_energy0 = 0, kinetic_energy0 = 0;                      ///< U_0, E_K0 (on-step) [J]
  double servo_error_max = 0, servo_error_sum2 = 0; ///< |sigma_x - target|/target while driving
  std::int64_t servo_error_samples = 0;
  double work_total_max = 0; ///< max |W| so far [J]
  double residual_max = 0;   ///< max |R| so far [J]
  int finished = 0;          ///< the run reached its end condition
  int seen_any = 0;          ///< `last` holds a step
  StepState last;            ///< the last step consumed
};
static_assert(std::is_trivially_copyable<DriverState>::value, "stored as bytes");

struct Checkpoint {
  SystemState system;
  AvalancheRecorderState recorder;
  DriverState driver;
  std::vector<TraceRow> trace_buffer; ///< rows kept before a possible onset
  std::string slot;                   ///< the slot it was read from ("slot0", "slot1")
  std::string physics_toml; ///< the physics keys the run was made with (physicsToml), if stored
};

/// The keys that may change when a run is resumed (they do not change its physics).
bool changeableOnResume(const std::string& key);
/// Those keys, in words, for the messages that refuse another key.
std::string changeableOnResumeKeys();
/// The configuration's keys that change the physics (all but changeableOnResume), as TOML
/// lines "key = value"; stored with every checkpoint.
std::string physicsToml(const Config& config);

/// The newest slot of /checkpoint that is complete, readable and consistent: every dataset of
/// the right shape and finite, IDs a permutation, neighbour slots in range, the stored row counts
/// within the file's columns, and the state agreeing with `config` (particle count, friction,
/// damping, driving, the physics keys stored with it). Reads only. A slot that fails is passed
/// over for the other one (with a line in `skipped`); when both fail, throws gavel::Error naming
/// each slot's problem.
Checkpoint readValidCheckpoint(const hdf5::File& file, const std::string& path,
                               const Config& config, std::vector<std::string>* skipped = nullptr);

/// Reads the stored state of a run file (for `gavel export`); the current slot, checked for
/// shapes and finite values.
SystemState readCheckpointState(const hdf5::File& file, const std::string& path);

} // namespace gavel::host
