#pragma once
/// \file Config.hpp
/// The input of `gavel run`: every simulation parameter, typed, with its unit (SI; 2D bodies are
/// disks of unit thickness, so a stress is N/m and an energy J per metre of thickness). A
/// configuration starts from `Config::defaults()` or a preset (the paper's Table I samples,
/// `demo`, `ci`), takes a TOML file and `--set key=value` overrides, and is checked by
/// `validate()` before a run starts. `toToml()` writes the full resolved configuration (every
/// key, with its unit) that the run file stores in /config/toml; it reads back bitwise.
/// Section numbers in the comments below are those of docs/method.md.
///
/// Typical use (the `gavel run` driver):
///   Config config = Config::load(argument);            // preset name or .toml path
///   for (const auto& assignment : set_options) config.set(assignment);
///   config.validate();                                  // throws gavel::Error
///   std::string stored = config.toToml();
///
/// Every key, its type, unit, default, range and meaning is listed by `configKeys()`
/// (ConfigKeys.hpp) and documented in docs/configuration.md (generated from the same table).
/// Errors throw gavel::Error with a message that names the key, the value and the expectation.
#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace gavel::host {

/// The value of a required real key that no preset, file or --set has given (NaN).
inline constexpr double unset_real = std::numeric_limits<double>::quiet_NaN();

/// [run]: what the run is and where it runs.
struct RunSection {
  std::string preset;               ///< the preset this configuration started from ("" = none) [-]
  std::int64_t seed = 1;            ///< random seed of the sample generator [-], >= 0
  std::string backend = "default";  ///< Kokkos backend: "default" | "serial" | "openmp" | "cuda"
  std::string step_kernel = "auto"; ///< "auto" | "launches" | "resident" (host/System.hpp StepPath)
  int resident_teams = 0; ///< teams per sample of the resident step [1], 0: chosen (System)
};

/// [sample]: the disks and the box (docs/method.md sections 0, 5.1 and 4.3).
struct SampleSection {
  int particles = 0;                      ///< N [1], >= 2; required (no default)
  double radius_min = 0.8e-3;             ///< r_min of the uniform radius distribution [m]
  double radius_max = 1.2e-3;             ///< r_max [m], >= r_min
  double mean_radius = 1.0e-3;            ///< <r> after the exact-size rescale (section 5.5) [m]
  double aspect_ratio = 2.0;              ///< box height / width [1]
  double porosity = unset_real;           ///< phi_0, target porosity [1], in [0, 1); required
  std::string packing = "dense";          ///< "dense" | "loose": informational label
  double mean_mass_over_stiffness = 6.25; ///< <m>/k_n [s^2]: density scaling (section 4.3)
};

/// [contact]: linear contact law (docs/method.md section 2).
struct ContactSection {
  double normal_stiffness = 1.0e9;     ///< k_n, ball-ball [N/m]
  double tangential_stiffness = 1.0e9; ///< k_t, ball-ball [N/m]
  double wall_stiffness = 1.0e9;       ///< k_n^bw, ball-wall [N/m]
  double friction = 0.5;               ///< mu, deviatoric stage [1]
};

/// [damping]: local (Cundall) damping (docs/method.md section 3.1).
struct DampingSection {
  double alpha = 0.05;             ///< alpha, deviatoric stage [1], in [0, 1)
  double alpha_preparation = 0.05; ///< alpha during compaction [1], in [0, 1)
};

/// [timestep]: the critical-timestep rule (docs/method.md section 4.1).
struct TimestepSection {
  double safety = 0.8;       ///< safety factor s_f [1], in (0, 1]
  double coordination = 6.0; ///< Z of the static bound [1], > 0
};

/// [neighbor]: Verlet lists and host batching (docs/method.md section 10).
struct NeighborSection {
  double skin = 2.0e-4;   ///< Verlet skin [m]
  int capacity = 16;      ///< initial neighbour slots per particle [slots]
  bool reorder = true;    ///< sort particles into cell order at rebuilds
  int batch_steps = 1000; ///< steps between host synchronisations [steps]
};

/// [preparation]: placement, radius inflation, friction calibration, equilibration
/// (docs/method.md section 5).
struct PreparationSection {
  /// sigma_0 [N/m]; empty: the same as loading.confining_stress (see preparationConfiningStress).
  std::optional<double> confining_stress;
  double initial_scale = 1.5; ///< lambda_0, radii divided by it at placement (5.2) [1], >= 1
  int growth_interval = 10;   ///< n_g, steps between radius multiplications [steps]
  double growth_fast = 2.0;   ///< g_fast: M_max - 1 = g_fast sigma_0 / k_n before sigma_0 [1]
  double growth_slow = 0.2;   ///< g_slow: M_max - 1 = g_slow sigma_0 / k_n after sigma_0 [1]
  int taps = 0; ///< taps after the inflation settles, each followed by more inflation [1]
  /// kinetic energy of a tap per disk, in units of sigma_0 <r>^2 [1]
  double tap_energy = 0.2;
  /// mu_comp, compaction friction [1]; empty: "calibrate" (bisection from friction_start, 5.4).
  std::optional<double> friction;
  double friction_start = 0.0;          ///< first guess of mu_comp for the calibration [1]
  double calibration_tolerance = 0.003; ///< porosity tolerance of the calibration [1]
  int calibration_iterations = 10;      ///< most calibration preparations [1]
  double stress_tolerance = 1.0e-3;     ///< |sigma_wall - sigma_0| / sigma_0 stop criterion [1]
  double unbalanced_tolerance = 1.0e-4; ///< unbalanced-force ratio R_u stop criterion [1]
  std::int64_t max_steps = 20000000;    ///< safety cap per preparation stage [steps]
};

/// [loading]: the deviatoric stage and its kinetic-energy gate (docs/method.md sections 6 and 8).
struct LoadingSection {
  double confining_stress = unset_real; ///< sigma_x, lateral servo target [N/m]; required
  double strain_rate = unset_real;      ///< eps_dot_y per scaled second (4.3) [1/s]; required
  double halt_factor = 3.0;             ///< K_h / K_D [1]
  double resume_factor = 0.15;          ///< K_r / K_D [1], < halt_factor
  double until_strain = unset_real;     ///< stop when eps_y reaches it [1]; required
  std::int64_t max_avalanches = 0;      ///< stop after this many avalanches; 0 = no limit [1]
  double servo_gain = 0.5;              ///< alpha of the wall servo gain (6.2) [1], in (0, 1]
  double servo_cap = 0.1;               ///< |v_w| dt <= servo_cap delta_ref [1]
  double servo_search = 0.01;           ///< inward step of a contactless wall, in delta_ref [1]
  std::int64_t restart_window = 1000;   ///< restart-artefact window after a restart [steps]
  /// E_K the gate compares with K_h and K_r: "network" (disks with at least one contact) or
  /// "total" (all disks, the paper's literal E_K); see docs/method-notes.md
  std::string gate_energy = "network";
};

/// [output]: what the run file receives and how often (docs/format.md).
struct OutputSection {
  std::int64_t timeseries_interval = 1000; ///< time-series row interval while driving [steps]
  int relaxation_interval =
      10; ///< n_s, sampling while relaxing (docs/method.md section 8.3) [steps]
  /// time-series row interval while the driving is halted [steps]; the catalog does not depend
  /// on it (it is measured from every step)
  std::int64_t timeseries_relaxation_interval = 100;
  std::vector<std::int64_t> traces{0, 1, 2, 3, 4}; ///< avalanche indices with a high-rate trace
  int trace_stride = 5;                            ///< steps between trace samples [steps]
  std::int64_t trace_before = 2000;                ///< trace steps recorded before an onset [steps]
  std::vector<double> snapshot_strains;            ///< eps_y of particle snapshots [1], ascending
  /// n: without snapshot_strains, snapshots at eps_y = k until_strain / n, k = 0..n; 0: none [1]
  std::int64_t snapshot_intervals = 10;
  double checkpoint_interval = 600.0; ///< wall-clock time between checkpoints [s]
  double flush_interval = 30.0;       ///< wall-clock time between file flushes [s]
};

class Config {
public:
  RunSection run;
  SampleSection sample;
  ContactSection contact;
  DampingSection damping;
  TimestepSection timestep;
  NeighborSection neighbor;
  PreparationSection preparation;
  LoadingSection loading;
  OutputSection output;

  /// gavel's defaults (docs/method.md section 14 lists the choices among them). The sample-defining
  /// keys without a default (sample.particles, sample.porosity, loading.confining_stress,
  /// loading.strain_rate, loading.until_strain) are left unset (N = 0, the reals `unset_real` =
  /// NaN): validate() rejects them until given.
  static Config defaults();

  /// Parses TOML text over defaults(), or over the preset that `[run] preset = "..."` names.
  /// Unknown keys, wrong types and out-of-range values throw; `origin` names the file in
  /// messages. Cross-key consistency is checked by validate().
  static Config fromToml(const std::string& text, const std::string& origin);

  /// A preset name (exact, see presets()) or the path of a TOML file.
  static Config load(const std::string& preset_or_path);

  /// One `--set key=value` override; the value is parsed by the key's type (numbers, integers,
  /// true/false, strings with or without quotes, arrays like [0,1,2]).
  void set(const std::string& assignment);

  /// Every check: each key's type and range, keys without default given, and the cross-checks
  /// (resume < halt factor, radius order, box size, placement, snapshot strains).
  void validate() const;

  /// The full resolved configuration: every key (preparation.confining_stress resolved), a
  /// `# [unit] meaning` comment per key and the derived quantities in a header comment.
  std::string toToml() const;

  // --- derived quantities (SI) ---
  /// sigma_0 [N/m]: preparation.confining_stress, or loading.confining_stress when not given.
  double preparationConfiningStress() const;
  /// Whether the compaction friction is calibrated (preparation.friction = "calibrate").
  bool calibratesFriction() const { return !preparation.friction.has_value(); }
  /// <r^2> [m^2] of the final radii: uniform on [r_min, r_max], rescaled by
  /// s = mean_radius / ((r_min + r_max) / 2): s^2 (r_max^3 - r_min^3) / (3 (r_max - r_min)).
  double meanSquareRadius() const;
  /// A = N pi <r^2> / (1 - phi_0) [m^2].
  double boxArea() const;
  /// w = sqrt(A / aspect_ratio) [m].
  double boxWidth() const;
  /// h = aspect_ratio w [m].
  double boxHeight() const;
  /// (1 - phi_0) / lambda_0^2: area fraction of the initial random placement [1].
  double placementSolidFraction() const;
  /// <m> = mean_mass_over_stiffness k_n (1 s)^2 [kg] (per metre of thickness).
  double meanMass() const;
  /// rho_s = <m> / (pi <r^2>) [kg/m^2] (per metre of thickness, numerically kg/m^3).
  double solidDensity() const;
  /// S = strain_rate sqrt(<m> / k_n) [1]: the only dimensionless rate (docs/method.md section 4.3).
  double scaledStrainRate() const;
  /// The strains eps_y [1] that get a snapshot (/snapshots), ascending: output.snapshot_strains
  /// when it is not empty, else k loading.until_strain / n for k = 0..n with
  /// n = output.snapshot_intervals (none for n = 0). BiaxialRun takes each at the first
  /// time-series row step that reaches it while driving (docs/runs.md).
  std::vector<double> snapshotStrains() const;
  /// K_D at the start of loading, (1/6) N <m> (h strain_rate)^2 with h = boxHeight() [J].
  double referenceKineticEnergy() const;
};

/// Keys whose values differ (doubles compared bitwise, preparation.confining_stress resolved).
std::vector<std::string> differingKeys(const Config& a, const Config& b);
inline bool operator==(const Config& a, const Config& b) {
  return differingKeys(a, b).empty();
}
inline bool operator!=(const Config& a, const Config& b) {
  return !(a == b);
}

/// One built-in preset.
struct PresetInfo {
  std::string name;
  std::string description; ///< one line
  Config config;
};

/// Every preset, Table I order, then demo and ci.
std::vector<PresetInfo> presets();
/// The preset names, in presets() order.
std::vector<std::string> presetNames();
/// Whether `name` is a preset (exact, case-sensitive).
bool isPreset(const std::string& name);
/// The configuration of a preset; throws gavel::Error naming the presets when unknown.
Config preset(const std::string& name);
/// The `gavel presets` table: name, N, sigma_x, strain rate, phi_0, packing, S, description.
std::string formatPresetTable();
/// The same table in Markdown (docs/configuration.md).
std::string formatPresetTableMarkdown();

} // namespace gavel::host
