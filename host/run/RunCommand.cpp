#include "host/run/RunCommand.hpp"
#include "core/Error.hpp"
#include "host/config/Config.hpp"
#include "host/config/ConfigKeys.hpp"
#include "host/run/BiaxialRun.hpp"
#include "host/run/ConfigParameters.hpp"
#include "host/run/Preparation.hpp"
#include "host/run/Progress.hpp"
#include "host/run/RunFile.hpp"
#include "kernels/LoadingReference.hpp"
#include <Kokkos_Core.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "host/GavelVersion.hpp"

namespace gavel::host {

namespace {

/// Records the signal; loading checkpoints at its next safe point, preparation stops at once.
extern "C" void requestStop(int signal) {
  g_stop_requested = signal;
}

/// SIGINT, SIGTERM and SIGHUP (a closed terminal or a batch system's stop) stop a run the same
/// way. Installed once the configuration is read: until then a signal ends the process at once.
void catchStopSignals() {
  g_stop_requested = 0;
  std::signal(SIGINT, requestStop);
  std::signal(SIGTERM, requestStop);
  std::signal(SIGHUP, requestStop);
}

/// The shell's convention: 128 + the signal number (SIGINT 130, SIGTERM 143, SIGHUP 129).
int signalStatus() {
  return 128 + static_cast<int>(g_stop_requested);
}

/// --until-strain, which only the command line can give a NaN or a negative value.
void checkUntilStrain(double until_strain) {
  if (!(until_strain > 0 && until_strain < 1))
    throw Error("gavel run: --until-strain must be in (0, 1), got " + formatReal(until_strain));
}

/// Below this many disks a CPU step is too short to pay for the parallel region: "default"
/// runs them on Serial, which gives bitwise the same results as OpenMP (fixed-order block
/// reductions). Measured: N = 200, 1e3-step chunks: Serial 12 us/step, OpenMP (2 threads) 15.
constexpr std::int64_t kSerialBelow = 2000;

/// Turns the runtime backend name into a template parameter: `gavel run`, new or resumed,
/// dispatches on run.backend through this one helper.
template <class F>
int withBackend(const std::string& name, [[maybe_unused]] std::int64_t particles, F&& body) {
  if (name == "default") {
#ifdef KOKKOS_ENABLE_SERIAL
    if (Kokkos::SpaceAccessibility<Kokkos::HostSpace,
                                   Kokkos::DefaultExecutionSpace::memory_space>::accessible &&
        particles < kSerialBelow)
      return body(Kokkos::Serial());
#endif
    return body(Kokkos::DefaultExecutionSpace());
  }
#ifdef KOKKOS_ENABLE_SERIAL
  if (name == "serial") return body(Kokkos::Serial());
#endif
#ifdef KOKKOS_ENABLE_OPENMP
  if (name == "openmp") return body(Kokkos::OpenMP());
#endif
#ifdef KOKKOS_ENABLE_CUDA
  if (name == "cuda") return body(Kokkos::Cuda());
#endif
  throw Error("gavel run: key 'run.backend' = '" + name +
              "' is not compiled in; available: default " + availableBackends());
}

std::string isoNow() {
  std::time_t t = std::time(nullptr);
  char buffer[32];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&t));
  return buffer;
}

SystemParameters loadingParameters(const Config& c) {
  return systemParameters(c, c.contact.friction, c.damping.alpha);
}

template <class ExecSpace>
RunOutcome loadAndRun(const Config& config, System<ExecSpace>& system, RunFile& file,
                      Progress& progress, const RunOptions& options, const Checkpoint* checkpoint) {
  // The resident step is one team per sample, and a team on a host backend is one thread: a
  // single run on it leaves the other threads idle (a run made on Cuda with the resident step
  // and resumed on OpenMP keeps the key from its file).
  const int threads = static_cast<int>(ExecSpace().concurrency());
  if (!options.grouped && config.run.step_kernel == "resident" && threads > 1 &&
      Kokkos::SpaceAccessibility<Kokkos::HostSpace, typename ExecSpace::memory_space>::accessible)
    progress.warn(std::string("gavel: warning: run.step_kernel = \"resident\" runs this sample "
                              "on one of ") +
                  ExecSpace::name() + "'s " + std::to_string(threads) +
                  " threads; --set run.step_kernel=launches (allowed on --resume) spreads each "
                  "step over all of them, with the same bits");
  BiaxialRun<ExecSpace> run(config, system, file, progress);
  if (checkpoint)
    run.resume(*checkpoint);
  else {
    run.begin();
  }
  RunLimits limits;
  limits.stop_at_step = options.stop_at_step;
  limits.deadline = g_wall_deadline;
  if (options.until_strain_given) limits.stop_strain = options.until_strain;
  return run.run(limits);
}

void report(Progress& progress, const Config& config, const RunOutcome& o,
            const std::string& path) {
  std::ostringstream line;
  line.precision(4);
  line << "gavel: "
       << (o.finished      ? "finished"
           : o.out_of_time ? "stopped at the wall-time limit"
                           : "stopped")
       << " at step " << o.steps << ", eps_y " << o.strain_y << ", " << o.avalanches
       << " avalanches in " << o.seconds << " s of loading (" << o.steps_run << " steps, "
       << (o.seconds > 0 ? o.steps_run / o.seconds : 0.0) << " steps/s)\n"
       << "gavel: S = strain_rate sqrt(<m>/k_n) = " << config.scaledStrainRate()
       << "; energy residual " << o.energy_residual_relative
       << " of the input work; servo error |sigma_x - target|/target while driving: max "
       << o.servo_error_max << ", rms " << o.servo_error_rms << "\n"
       << "gavel: run file " << path;
  if (!o.finished) line << " (checkpointed; continue with: gavel run --resume " << path << ")";
  progress.note(line.str());
  if (o.energy_residual_max_relative > kEnergyResidualBound) {
    std::ostringstream warning;
    warning.precision(3);
    warning << "gavel: warning: the energy balance does not close: max |residual| / max |work| = "
            << o.energy_residual_max_relative << " is beyond the bound " << kEnergyResidualBound
            << " (docs/runs.md); " << path << " says so (energy_residual_bound_exceeded = 1)";
    progress.warn(warning.str());
  }
}

} // namespace

void requestRunStop(int signal) {
  g_stop_requested = signal;
}

std::string availableBackends() {
  std::string s;
#ifdef KOKKOS_ENABLE_SERIAL
  s += "serial ";
#endif
#ifdef KOKKOS_ENABLE_OPENMP
  s += "openmp ";
#endif
#ifdef KOKKOS_ENABLE_CUDA
  s += "cuda ";
#endif
  if (!s.empty()) s.pop_back();
  return s;
}

std::string defaultOutput(const Config& config, const std::string& target) {
  if (!config.run.preset.empty() && target == config.run.preset) return config.run.preset + ".h5";
  auto slash = target.find_last_of('/');
  std::string stem = target.substr(slash == std::string::npos ? 0 : slash + 1);
  auto dot = stem.find_last_of('.');
  if (dot != std::string::npos) stem = stem.substr(0, dot);
  return stem + ".h5";
}

namespace {

/// What a failure after the run file was created means for it, for the end of the message.
std::string fileOutcome(const RunFile& file) {
  if (file.isPartial())
    return "; the run had no checkpoint yet, so nothing was kept (" + file.path() +
           (std::filesystem::exists(file.path()) ? " is unchanged)" : " was not created)");
  return "; " + file.path() + " keeps its checkpoint at step " +
         std::to_string(file.checkpointStep()) + ": continue with gavel run --resume " +
         file.path();
}

template <class Body>
void failingWith(RunFile& file, Body&& body) {
  try {
    body();
  } catch (const Error& e) {
    file.markFailed();
    throw Error(std::string(e.what()) + fileOutcome(file));
  }
}

} // namespace

int runCommand(const RunOptions& options) {
  // a stop that ended an earlier run of this process (the Python package runs several) is done
  if (!options.grouped) g_stop_requested = 0;
  if (!(options.max_wall_time > 0)) {
    std::ostringstream value;
    value << options.max_wall_time;
    throw Error("gavel run: --max-wall-time = " + value.str() +
                " is not a positive number of seconds");
  }
  if (std::isfinite(options.max_wall_time)) {
    g_wall_deadline =
        options.start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                            std::chrono::duration<double>(options.max_wall_time));
  } else {
    g_wall_deadline = std::chrono::steady_clock::time_point::max();
  }
  if (!(options.progress_interval > 0 && std::isfinite(options.progress_interval))) {
    std::ostringstream value;
    value << options.progress_interval;
    throw Error("gavel run: --progress-interval = " + value.str() +
                " is not a positive number of seconds");
  }
  Progress progress(options.quiet, options.progress_interval,
                    options.log != nullptr ? options.log : stderr);
  if (options.on_progress)
    progress.observe(options.on_progress, options.on_progress_interval, options.start);
  RunOutcome outcome;
  std::string path;
  if (options.until_strain_given) checkUntilStrain(options.until_strain);
  try {
    if (options.resume.empty()) {
      Config config = Config::load(options.target);
      for (const auto& s : options.sets) config.set(s);
      // --until-strain is a stop: the configuration keeps its end (raised to the stop if that
      // lies beyond it), which a resume continues to
      if (options.until_strain_given)
        config.loading.until_strain = std::max(config.loading.until_strain, options.until_strain);
      config.validate();
      path = options.out.empty() ? defaultOutput(config, options.target) : options.out;
      RunIdentity id;
      id.gavel_version = GAVEL_VERSION;
      id.git_commit = GAVEL_GIT_COMMIT;
      id.created = isoNow();
      id.preset = config.run.preset;
      id.seed = config.run.seed;
      outcome.finished = false;
      if (!options.grouped) catchStopSignals();
      const int status = withBackend(config.run.backend, config.sample.particles, [&](auto space) {
        using Space = decltype(space);
        id.backend = Space::name();
        RunFile file = RunFile::create(path, options.overwrite, id, config.toToml());
        file.setPhysics(physicsToml(config));
        failingWith(file, [&]() {
          std::ostringstream line;
          line << "gavel: " << (config.run.preset.empty() ? options.target : config.run.preset)
               << ": N = " << config.sample.particles
               << ", sigma_x = " << config.loading.confining_stress << " N/m, strain rate "
               << config.loading.strain_rate << " /s (S = " << config.scaledStrainRate()
               << "), target porosity " << config.sample.porosity << ", backend " << Space::name()
               << " (" << space.concurrency() << " threads), run file " << path;
          progress.note(line.str());
          Preparation<Space> preparation(space, config, progress);
          PreparationReport prep;
          auto system = preparation.run(prep);
          SampleRecord sample;
          const auto particles = system->hostParticles();
          const std::size_t n = particles.size();
          sample.radius.resize(n);
          sample.position.resize(2 * n);
          for (std::size_t i = 0; i < n; ++i) {
            const auto at = static_cast<std::size_t>(particles.id[i]);
            sample.radius[at] = particles.radius[i];
            sample.position[2 * at] = particles.x[i];
            sample.position[2 * at + 1] = particles.y[i];
          }
          sample.particles = static_cast<std::int64_t>(n);
          sample.porosity0 = prep.porosity;
          sample.friction_compaction = prep.friction_compaction;
          sample.width0 = prep.width;
          sample.height0 = prep.height;
          sample.mean_mass = prep.mean_mass;
          sample.confining_stress = config.loading.confining_stress;
          sample.strain_rate = config.loading.strain_rate;
          sample.rate_parameter = kernels::scaledStrainRate(
              config.loading.strain_rate, prep.mean_mass / config.contact.normal_stiffness);
          sample.timestep = prep.timestep;
          sample.coordination0 = prep.observables.coordination;
          sample.coordination_mechanical0 = prep.observables.coordination_mechanical;
          sample.anisotropy0 = prep.observables.anisotropy_signed;
          sample.rigidity_ratio0 = prep.observables.rigidity_ratio;
          sample.preparation_steps = static_cast<double>(prep.steps);
          sample.velocity_resets = prep.quenches;
          sample.calibration_friction = prep.trial_friction;
          sample.calibration_porosity = prep.trial_porosity;
          for (int k = 0; k < kernels::kWallCount; ++k)
            sample.wall_position[k] = system->control().kinematics.wall_position[k];
          sample.porosity_target = config.sample.porosity;
          sample.porosity_tolerance = config.preparation.calibration_tolerance;
          sample.porosity_warning = prep.porosity_warning;
          file.writeSample(sample);
          outcome = loadAndRun(config, *system, file, progress, options, nullptr);
        });
        report(progress, config, outcome, path);
        return 0;
      });
      if (status != 0) return status;
    } else {
      path = options.resume;
      RunFile file = RunFile::openForResume(path);
      if (file.restoredFromBackup())
        progress.warn("gavel: warning: " + path +
                      " was not closed by the process that wrote it (killed, or it ended "
                      "with an error); restored from " +
                      RunFile::backupPath(path) + ", its copy at its last checkpoint");
      Config config = Config::fromToml(file.configToml(), path + ":/config/toml");
      const Config stored = config;
      for (const auto& s : options.sets) config.set(s);
      if (options.until_strain_given)
        config.loading.until_strain = std::max(config.loading.until_strain, options.until_strain);
      config.validate();
      for (const auto& key : differingKeys(stored, config)) {
        if (!changeableOnResume(key))
          throw Error("gavel run --resume: key '" + key +
                      "' would change the physics of the run in " + path + "; only " +
                      changeableOnResumeKeys() + " may change on resume");
      }
      // the whole checkpoint is read and checked before anything is written
      std::vector<std::string> skipped;
      const Checkpoint checkpoint = file.readCheckpoint(stored, &skipped);
      for (const auto& line : skipped)
        progress.warn("gavel: warning: " + line + "; resuming from /checkpoint/" + checkpoint.slot +
                      " (step " + std::to_string(checkpoint.system.control.step) + ")");
      if (!options.grouped) catchStopSignals();
      file.setPhysics(physicsToml(config));
      failingWith(file, [&]() {
        if (config != stored) {
          file.file().openGroup("config").remove("toml");
          file.file().openGroup("config").writeStringDataset(
              "toml", config.toToml(), "the full resolved configuration (TOML)");
        }
        file.truncateTo(checkpoint.driver);
      });
      const int status = withBackend(config.run.backend, config.sample.particles, [&](auto space) {
        using Space = decltype(space);
        const std::string stored_backend = file.file().readAttribute<std::string>("backend");
        // host backends (Serial, OpenMP at any thread count) give the same bits; a device does
        // not
        const bool was_device = stored_backend != "Serial" && stored_backend != "OpenMP";
        const bool is_device =
            !Kokkos::SpaceAccessibility<Kokkos::HostSpace,
                                        typename Space::memory_space>::accessible;
        if (was_device != is_device)
          progress.note(std::string("gavel: warning: the run was made on ") + stored_backend +
                        ", it continues on " + Space::name() +
                        " (the continuation agrees to rounding, not bitwise)");
        System<Space> system(space, loadingParameters(config), checkpoint.system.particles);
        std::ostringstream line;
        line << "gavel: resuming " << path << " at step " << checkpoint.system.control.step
             << " (eps_y " << checkpoint.driver.last.strain_y << ", "
             << checkpoint.recorder.next_index << " avalanches) on " << Space::name();
        progress.note(line.str());
        failingWith(file, [&]() {
          outcome = loadAndRun(config, system, file, progress, options, &checkpoint);
        });
        report(progress, config, outcome, path);
        return 0;
      });
      if (status != 0) return status;
    }
  } catch (const Error& e) {
    // a signal that stopped the preparation (which has no checkpoint) ends with its own status
    if (!g_stop_requested) throw;
    progress.clear();
    std::fprintf(options.log != nullptr ? options.log : stderr, "%s\n", e.what());
    return signalStatus();
  }
  if (outcome.interrupted && g_stop_requested) return signalStatus();
  return outcome.out_of_time ? kExitOutOfWallTime : 0;
}

} // namespace gavel::host
