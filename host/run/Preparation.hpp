#pragma once
/// \file Preparation.hpp
/// Sample preparation (docs/method.md section 5): random placement of shrunken disks, radius
/// inflation to the isotropic stress with the compaction friction, calibration of that friction to
/// the target porosity, then friction 0.5, exact mean radius, equilibration with four servo walls.
#include "core/Error.hpp"
#include "host/System.hpp"
#include "host/Timestep.hpp"
#include "host/config/Config.hpp"
#include "host/run/Calibration.hpp"
#include "host/run/ConfigParameters.hpp"
#include "host/run/Progress.hpp"
#include "kernels/LoadingReference.hpp"
#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdint>
#include <memory>
#include <random>
#include <sstream>
#include <vector>

namespace gavel::host {

/// Set by SIGINT/SIGTERM; preparation stops at once (it has no checkpoint), loading
/// checkpoints at the next safe point.
inline volatile std::sig_atomic_t g_stop_requested = 0;

/// The end of --max-wall-time (steady clock); time_point::max() when there is none. Preparation
/// has no checkpoint, so it fails when the time runs out; loading checkpoints before it.
inline std::chrono::steady_clock::time_point g_wall_deadline =
    std::chrono::steady_clock::time_point::max();

inline void stopIfRequested(const char* stage) {
  if (g_stop_requested)
    throw Error(std::string("gavel: interrupted during ") + stage +
                "; the preparation is not checkpointed, run the command again to start over");
  if (std::chrono::steady_clock::now() >= g_wall_deadline)
    throw Error(std::string("gavel: --max-wall-time ran out during ") + stage +
                "; the preparation is not checkpointed: give the run more wall time");
}

/// Uniform double in [0, 1) from the top 53 bits of a 64-bit Mersenne twister: the same
/// numbers on every platform (std::uniform_real_distribution is implementation-defined).
class UniformSource {
public:
  explicit UniformSource(std::uint64_t seed)
      : _engine(seed) {}
  double next() { return static_cast<double>(_engine() >> 11) * 0x1.0p-53; }
  double between(double lo, double hi) { return lo + (hi - lo) * next(); }

private:
  std::mt19937_64 _engine;
};

/// The initial state: final radii by global ID, disks of radius r_i / lambda_0 placed at random
/// without overlaps in the box of the target porosity (docs/method.md sections 5.1 and 5.2).
/// Deterministic in the seed.
struct InitialSample {
  std::vector<double> radius;   ///< final (nominal) radii [m]
  std::vector<double> x, y;     ///< centres [m], box centred at the origin
  double width = 0, height = 0; ///< [m]
};

inline InitialSample placeSample(const Config& config) {
  const auto n = static_cast<std::size_t>(config.sample.particles);
  UniformSource uniform(static_cast<std::uint64_t>(config.run.seed));
  InitialSample s;
  s.radius.resize(n);
  // radii uniform in [r_min, r_max], then rescaled so that their mean is mean_radius exactly
  double sum = 0, sum2 = 0;
  for (auto& r : s.radius) {
    r = uniform.between(config.sample.radius_min, config.sample.radius_max);
    sum += r;
  }
  const double scale = config.sample.mean_radius * n / sum;
  for (auto& r : s.radius) {
    r *= scale;
    sum2 += r * r;
  }
  const double area = 3.14159265358979323846 * sum2 / (1.0 - config.sample.porosity);
  s.width = std::sqrt(area / config.sample.aspect_ratio);
  s.height = config.sample.aspect_ratio * s.width;
  const double lambda = config.preparation.initial_scale;
  double r_max = 0;
  for (double r : s.radius) r_max = std::max(r_max, r / lambda);
  const double cell = 2.0 * r_max;
  const int nx = std::max(1, static_cast<int>(s.width / cell));
  const int ny = std::max(1, static_cast<int>(s.height / cell));
  std::vector<std::vector<std::uint32_t>> grid(static_cast<std::size_t>(nx) * ny);
  s.x.resize(n);
  s.y.resize(n);
  const double hw = 0.5 * s.width, hh = 0.5 * s.height;
  for (std::size_t i = 0; i < n; ++i) {
    const double r = s.radius[i] / lambda;
    bool placed = false;
    for (int attempt = 0; attempt < 100000 && !placed; ++attempt) {
      const double x = uniform.between(-hw + r, hw - r), y = uniform.between(-hh + r, hh - r);
      const int cx = std::min(nx - 1, static_cast<int>((x + hw) / cell));
      const int cy = std::min(ny - 1, static_cast<int>((y + hh) / cell));
      bool free = true;
      for (int gy = std::max(0, cy - 1); gy <= std::min(ny - 1, cy + 1) && free; ++gy)
        for (int gx = std::max(0, cx - 1); gx <= std::min(nx - 1, cx + 1) && free; ++gx)
          for (std::uint32_t j : grid[static_cast<std::size_t>(gy) * nx + gx]) {
            const double dx = s.x[j] - x, dy = s.y[j] - y, rs = s.radius[j] / lambda + r;
            if (dx * dx + dy * dy < rs * rs) {
              free = false;
              break;
            }
          }
      if (free) {
        s.x[i] = x;
        s.y[i] = y;
        grid[static_cast<std::size_t>(cy) * nx + cx].push_back(static_cast<std::uint32_t>(i));
        placed = true;
      }
    }
    if (!placed) {
      std::ostringstream msg;
      msg << "gavel::Preparation: could not place disk " << i << " of " << n
          << " without overlap (solid fraction at placement " << config.placementSolidFraction()
          << "); raise preparation.initial_scale or sample.porosity";
      throw Error(msg.str());
    }
  }
  return s;
}

/// What a finished preparation reports.
struct PreparationReport {
  double porosity = 0;            ///< phi_0 after equilibration [1]
  double friction_compaction = 0; ///< mu_comp used [1]
  double timestep = 0;            ///< dt of the loading stage [s]
  double mean_mass = 0;           ///< <m> [kg]
  double width = 0, height = 0;   ///< box after normalisation [m]
  std::int64_t steps = 0;         ///< all preparation steps, calibration trials included
  std::int64_t quenches = 0;      ///< velocity resets of the settling rule
  Observables observables;        ///< at the end of equilibration
  std::vector<double> trial_friction, trial_porosity; ///< calibration trials
  std::string calibration_failure; ///< why the calibration found no match (empty: it did)
  /// Empty, or why porosity misses sample.porosity by more than
  /// preparation.calibration_tolerance (with or without calibration).
  std::string porosity_warning;
};

template <class ExecSpace>
class Preparation {
public:
  using SystemType = System<ExecSpace>;

  Preparation(const ExecSpace& space, const Config& config, Progress& progress)
      : _space(space)
      , _config(config)
      , _progress(progress) {}

  /// Prepares the sample; returns the system at the reference state of the deviatoric stage.
  std::unique_ptr<SystemType> run(PreparationReport& report) {
    const InitialSample initial = placeSample(_config);
    std::unique_ptr<SystemType> system;
    if (!_config.calibratesFriction()) {
      system = prepareWith(*_config.preparation.friction, initial, report);
      report.friction_compaction = *_config.preparation.friction;
    } else {
      system = calibrate(initial, report);
    }
    report.porosity_warning = porosityWarning(report);
    if (!report.porosity_warning.empty())
      _progress.warn("gavel: warning: " + report.porosity_warning);
    system->setGroupPace(false); // the loading's batches do not pace a group
    return system;
  }

  /// Empty when the porosity reached is within preparation.calibration_tolerance of the
  /// target; otherwise what was missed and by how much.
  std::string porosityWarning(const PreparationReport& report) const {
    const double target = _config.sample.porosity;
    const double tolerance = _config.preparation.calibration_tolerance;
    if (std::fabs(report.porosity - target) <= tolerance) return "";
    std::ostringstream msg;
    msg << "the prepared sample has porosity " << report.porosity
        << ", target sample.porosity = " << target
        << " missed by more than preparation.calibration_tolerance = " << tolerance;
    if (_config.calibratesFriction()) {
      msg << " after " << report.trial_friction.size()
          << " calibration trials (mu_comp = " << report.friction_compaction << ")";
      if (!report.calibration_failure.empty()) msg << ": " << report.calibration_failure;
    } else {
      msg << " (preparation.friction = " << report.friction_compaction
          << " is fixed; \"calibrate\" searches the compaction friction)";
    }
    return msg.str();
  }

private:
  double sigma0() const { return _config.preparationConfiningStress(); }

  SystemParameters parameters(double friction, double alpha) const {
    return systemParameters(_config, friction, alpha);
  }

  double timestepFor(double smallest_mass) const {
    return criticalTimestep(smallest_mass, _config.contact.normal_stiffness,
                            _config.contact.tangential_stiffness, _config.timestep.coordination,
                            _config.timestep.safety);
  }

  /// K_r of the coming deviatoric stage for the current box height [J]: resume_factor K_D,
  /// evaluated as the K_D of resume_factor N disks (the product in the order it has always had).
  double resumeThreshold(double height, double mean_mass) const {
    const double v = height * _config.loading.strain_rate;
    return kernels::referenceKineticEnergy(_config.loading.resume_factor * _config.sample.particles,
                                           mean_mass, v);
  }

  struct Walls {
    double stress[kernels::kWallCount];
    double kinetic;
  };
  static Walls wallStress(const kernels::StepRecord& r) {
    Walls w;
    const double lx = r.wall_position[kernels::kRight] - r.wall_position[kernels::kLeft];
    const double ly = r.wall_position[kernels::kTop] - r.wall_position[kernels::kBottom];
    w.stress[kernels::kLeft] = r.wall_force[kernels::kLeft] / ly;
    w.stress[kernels::kRight] = r.wall_force[kernels::kRight] / ly;
    w.stress[kernels::kBottom] = r.wall_force[kernels::kBottom] / lx;
    w.stress[kernels::kTop] = r.wall_force[kernels::kTop] / lx;
    w.kinetic = r.energy.kinetic_energy;
    return w;
  }

  /// Per wall (servo equilibration) or for the mean of the four walls (inflation between fixed
  /// walls, where only the mean is controlled and a 2:1 box need not be isotropic).
  bool stressReached(const Walls& w, bool per_wall) const {
    const double tolerance = _config.preparation.stress_tolerance * sigma0();
    if (!per_wall) {
      const double mean = 0.25 * (w.stress[0] + w.stress[1] + w.stress[2] + w.stress[3]);
      return std::fabs(mean - sigma0()) < tolerance;
    }
    for (double s : w.stress)
      if (!(std::fabs(s - sigma0()) < tolerance)) return false;
    return true;
  }

  /// The stop criteria of docs/method.md section 5.3: wall stresses within tolerance, E_K below K_r
  /// of the loading stage, unbalanced-force ratio below tolerance. Rattlers (disks without
  /// contacts) keep their speed under local damping, which acts on forces only; once the stresses
  /// are reached and E_K is still above K_r, the velocities are zeroed (at most every `quench`
  /// steps) and the packing settles again from rest (counted in `quenches`).
  bool settled(SystemType& system, const Walls& w, bool per_wall, double height, double mean_mass,
               std::int64_t step, std::int64_t& last_quench, std::int64_t& quenches) const {
    if (!stressReached(w, per_wall)) return false;
    if (!(w.kinetic < resumeThreshold(height, mean_mass))) {
      if (step - last_quench >= 1000) {
        system.zeroVelocities();
        last_quench = step;
        ++quenches;
      }
      return false;
    }
    return system.observe().unbalanced_force_ratio < _config.preparation.unbalanced_tolerance;
  }

  /// Gives every disk the tap speed of preparation.tap_energy in a uniformly random direction.
  void tapPacking(SystemType& system, UniformSource& kicks) const {
    const auto p = system.hostParticles();
    const double r = _config.sample.mean_radius;
    const double energy = _config.preparation.tap_energy * sigma0() * r * r;
    std::vector<double> vx(p.size()), vy(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double speed = std::sqrt(2.0 * energy / p.mass[i]);
      const double angle = kicks.between(0.0, 2.0 * 3.14159265358979323846);
      vx[i] = speed * std::cos(angle);
      vy[i] = speed * std::sin(angle);
    }
    system.setVelocities(vx, vy);
  }

  /// One preparation with compaction friction mu_comp: inflation, then the end of compaction.
  std::unique_ptr<SystemType> prepareWith(double mu_comp, const InitialSample& initial,
                                          PreparationReport& report) {
    const auto n = initial.radius.size();
    const double lambda = _config.preparation.initial_scale;
    // density scaling (docs/method.md section 4.3): <m> = mean_mass_over_stiffness k_n with the
    // final radii
    double sum2 = 0;
    for (double r : initial.radius) sum2 += r * r;
    const double rho = _config.sample.mean_mass_over_stiffness * _config.contact.normal_stiffness *
                       n / (3.14159265358979323846 * sum2);
    HostParticles p;
    double smallest_mass = 1e300;
    for (std::size_t i = 0; i < n; ++i) {
      const double r = initial.radius[i] / lambda;
      const double m = rho * 3.14159265358979323846 * r * r;
      p.x.push_back(initial.x[i]);
      p.y.push_back(initial.y[i]);
      p.radius.push_back(r);
      p.mass.push_back(m);
      p.inertia.push_back(0.5 * m * r * r);
      p.id.push_back(static_cast<int>(i));
      smallest_mass = std::min(smallest_mass, m);
    }
    for (auto* v : {&p.vx, &p.vy, &p.omega, &p.fx, &p.fy, &p.torque}) v->assign(n, 0.0);
    auto system = std::make_unique<SystemType>(
        _space, parameters(mu_comp, _config.damping.alpha_preparation), p);
    system->setGroupPace(true); // its batches of `interval` or 100 steps pace a group's launches
    system->setWalls(-0.5 * initial.width, 0.5 * initial.width, -0.5 * initial.height,
                     0.5 * initial.height);
    system->setTimestep(timestepFor(smallest_mass));
    const double kn = _config.contact.normal_stiffness;
    const double s0 = sigma0();
    const double mean_mass_final = rho * 3.14159265358979323846 * sum2 / n;

    // radius inflation with fixed walls (docs/method.md section 5.3)
    kernels::StepRecord last{};
    auto keep = [&](const kernels::StepRecord* rows, std::size_t count) { last = rows[count - 1]; };
    const int interval = _config.preparation.growth_interval;
    double growth = _config.preparation.growth_fast * s0 / kn;
    bool reached = false;
    std::int64_t steps = 0, last_quench = 0;
    std::ostringstream stage;
    stage << "inflation mu_comp=" << mu_comp;
    const int taps = _config.preparation.taps;
    UniformSource kicks(static_cast<std::uint64_t>(_config.run.seed) ^ 0x7a9f3c5d2b1e4a68ULL);
    int tap = 0;
    for (std::int64_t cycle = 0;; ++cycle) {
      stopIfRequested("radius inflation");
      system->advance(interval, keep);
      steps += interval;
      const Walls w = wallStress(last);
      const double mean = 0.25 * (w.stress[0] + w.stress[1] + w.stress[2] + w.stress[3]);
      if (!reached && mean >= s0) {
        reached = true;
        growth = _config.preparation.growth_slow * s0 / kn;
      }
      if (reached && cycle % 20 == 0 &&
          settled(*system, w, false, initial.height, mean_mass_final, steps, last_quench,
                  report.quenches)) {
        if (tap == taps) break;
        // a tap (docs/method.md section 5.4, our densification): every disk gets a speed in a
        // random direction with kinetic energy tap_energy sigma_0 <r>^2; the packing rearranges,
        // and the inflation, which goes on, restores sigma_0 in whatever denser state it settles
        // into
        ++tap;
        tapPacking(*system, kicks);
        std::ostringstream detail;
        detail << "tap " << tap << " of " << taps << ", porosity " << system->observe().porosity;
        _progress.status(stage.str(), detail.str(), report.steps + steps, -1.0);
        continue;
      }
      const double multiplier = 1.0 + (s0 - mean) / s0 * growth;
      system->scaleRadii(multiplier);
      smallest_mass *= multiplier * multiplier;
      system->setTimestep(timestepFor(smallest_mass));
      if (cycle % 50 == 0) {
        std::ostringstream detail;
        detail << "sigma " << mean << " / " << s0 << " N/m, E_K " << w.kinetic << " J";
        _progress.status(stage.str(), detail.str(), report.steps + steps, -1.0);
      }
      if (steps > _config.preparation.max_steps)
        throw Error(
            "gavel::Preparation: radius inflation did not settle within preparation.max_steps = " +
            std::to_string(_config.preparation.max_steps) + " steps (mean wall stress " +
            std::to_string(mean) + " N/m, target " + std::to_string(s0) + ")");
    }

    // end of compaction (docs/method.md section 5.5): friction, exact mean radius, equilibration
    // with servo walls
    system->setFriction(_config.contact.friction);
    auto h = system->hostParticles();
    double radius_sum = 0;
    for (double r : h.radius) radius_sum += r;
    const double size_factor = _config.sample.mean_radius * n / radius_sum;
    system->scaleGeometry(size_factor, size_factor * size_factor);
    smallest_mass *= size_factor * size_factor;
    const double dt = timestepFor(smallest_mass);
    system->setTimestep(dt);
    auto& c = system->control();
    for (int k = 0; k < kernels::kWallCount; ++k) {
      c.wall_mode[k] = static_cast<int>(kernels::WallMode::Servo);
      c.wall_target_stress[k] = s0;
    }
    c.servo_relaxation = _config.loading.servo_gain;
    c.servo_cap = _config.loading.servo_cap;
    c.servo_search = _config.loading.servo_search;
    c.servo_reference_overlap = s0 / kn * 2.0 * _config.sample.mean_radius;
    system->pushControl();
    std::int64_t equilibration = 0;
    for (;;) {
      stopIfRequested("equilibration");
      system->advance(100, keep);
      equilibration += 100;
      const auto& k = system->control().kinematics;
      const double height = k.wall_position[kernels::kTop] - k.wall_position[kernels::kBottom];
      const Walls w = wallStress(last);
      if (settled(*system, w, true, height, mean_mass_final, steps + equilibration, last_quench,
                  report.quenches))
        break;
      if (equilibration % 2000 == 0) {
        std::ostringstream detail;
        detail << "sigma_x " << 0.5 * (w.stress[0] + w.stress[1]) << " sigma_y "
               << 0.5 * (w.stress[2] + w.stress[3]) << " N/m, E_K " << w.kinetic << " J";
        _progress.status("equilibration", detail.str(), report.steps + steps + equilibration, -1.0);
      }
      if (equilibration > _config.preparation.max_steps)
        throw Error(
            "gavel::Preparation: equilibration did not settle within preparation.max_steps = " +
            std::to_string(_config.preparation.max_steps) + " steps");
    }
    steps += equilibration;
    report.steps += steps;
    report.observables = system->observe();
    report.porosity = report.observables.porosity;
    report.timestep = dt;
    // the disks' own mean: the radii are back at their nominal values, so this is <m> of the
    // density scaling (the configuration's meanMass()) to rounding
    {
      const auto final_particles = system->hostParticles();
      double mass_sum = 0;
      for (double m : final_particles.mass) mass_sum += m;
      report.mean_mass = mass_sum / static_cast<double>(n);
    }
    const auto& k = system->control().kinematics;
    report.width = k.wall_position[kernels::kRight] - k.wall_position[kernels::kLeft];
    report.height = k.wall_position[kernels::kTop] - k.wall_position[kernels::kBottom];
    std::ostringstream line;
    line << "gavel: prepared with mu_comp = " << mu_comp << ": porosity " << report.porosity
         << " (target " << _config.sample.porosity << "), Z " << report.observables.coordination
         << ", " << steps << " steps, " << report.quenches << " velocity resets";
    _progress.note(line.str());
    return system;
  }

  /// The search of FrictionCalibration (host/run/Calibration.hpp) on mu_comp: porosity grows
  /// with the compaction friction (docs/method.md section 5.4). Keeps the trial closest to the
  /// target.
  std::unique_ptr<SystemType> calibrate(const InitialSample& initial, PreparationReport& report) {
    const double target = _config.sample.porosity;
    FrictionCalibration search(target, _config.preparation.calibration_tolerance,
                               _config.preparation.friction_start,
                               _config.preparation.calibration_iterations);
    std::unique_ptr<SystemType> best;
    PreparationReport best_report;
    double best_error = 1e300;
    while (search.searching()) {
      const double mu = search.friction();
      PreparationReport trial;
      trial.steps = report.steps;
      auto system = prepareWith(mu, initial, trial);
      report.steps = trial.steps;
      report.trial_friction.push_back(mu);
      report.trial_porosity.push_back(trial.porosity);
      const double error = trial.porosity - target;
      if (std::fabs(error) < best_error) {
        best_error = std::fabs(error);
        best = std::move(system);
        best_report = trial;
        best_report.friction_compaction = mu;
      }
      search.record(trial.porosity);
    }
    const auto trials_f = report.trial_friction;
    const auto trials_p = report.trial_porosity;
    const auto steps = report.steps;
    report = best_report;
    report.trial_friction = trials_f;
    report.trial_porosity = trials_p;
    report.steps = steps;
    report.calibration_failure = search.failure();
    return best; // a miss beyond the tolerance is reported by run()
  }

  ExecSpace _space;
  const Config& _config;
  Progress& _progress;
};

} // namespace gavel::host
