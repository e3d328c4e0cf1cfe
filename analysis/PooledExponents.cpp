#include "analysis/PooledExponents.hpp"

#include "analysis/detail/Numerics.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

namespace gavel::analysis {

using detail::formatNumber;

bool sameConfigurationValue(double a, double b) {
  return std::fabs(a - b) <= 1e-9 * std::max(std::fabs(a), std::fabs(b));
}

namespace {

bool sameRate(const std::optional<double>& a, const std::optional<double>& b) {
  if (!a || !b) return !a && !b;
  return sameConfigurationValue(*a, *b);
}

std::string groupLabel(const RunReport& run) {
  return (run.preset.empty() ? std::string("no preset") : run.preset) + "; N " +
         formatNumber(*run.particles) + "; sigma_x " + formatNumber(*run.confining_stress) +
         " N/m; strain rate " +
         (run.strain_rate ? formatNumber(*run.strain_rate) + " 1/s" : std::string("unknown"));
}

/// Mean, standard deviation and standard error of the values, for two or more.
std::optional<ExponentSpread> spread(const std::vector<double>& values) {
  if (values.size() < 2) return std::nullopt;
  ExponentSpread result;
  result.runs = values.size();
  result.mean = detail::mean(values);
  double sum = 0.0;
  for (double value : values) sum += (value - result.mean) * (value - result.mean);
  result.standard_deviation = std::sqrt(sum / static_cast<double>(values.size() - 1));
  result.standard_error = result.standard_deviation / std::sqrt(static_cast<double>(values.size()));
  return result;
}

/// The union of the members' events (each already rescaled with its own run's N and sigma_x);
/// a column counts as present when every member has it.
EventSizes unionOfSizes(const std::vector<RunReport>& reports, const PooledGroup& group) {
  EventSizes pooled;
  pooled.rescaled = true;
  pooled.has_energy = pooled.has_kinetic = pooled.has_duration = pooled.has_strain = true;
  const EventSizes& first = reports[group.runs.front()].sizes;
  pooled.energy_scale = first.energy_scale;
  pooled.kinetic_scale = first.kinetic_scale;
  for (std::size_t index : group.runs) {
    const EventSizes& sizes = reports[index].sizes;
    pooled.has_energy = pooled.has_energy && sizes.has_energy;
    pooled.has_kinetic = pooled.has_kinetic && sizes.has_kinetic;
    pooled.has_duration = pooled.has_duration && sizes.has_duration;
    pooled.has_strain = pooled.has_strain && sizes.has_strain;
  }
  // The conditional averages pair Delta U~ with K~ and T event by event, so a column that one
  // member lacks is left out for all of them rather than misaligned.
  for (std::size_t index : group.runs) {
    const EventSizes& sizes = reports[index].sizes;
    const auto append = [](bool keep, std::vector<double>& to, const std::vector<double>& from) {
      if (keep) to.insert(to.end(), from.begin(), from.end());
    };
    append(pooled.has_energy, pooled.energy, sizes.energy);
    append(pooled.has_kinetic, pooled.kinetic, sizes.kinetic);
    append(pooled.has_duration, pooled.duration, sizes.duration);
    append(pooled.has_strain, pooled.strain, sizes.strain);
  }
  return pooled;
}

/// The figures' densities of the pooled events (the names of the per-run details).
void pooledDensities(const std::vector<RunReport>& reports, const EventSizes& pooled,
                     const AnalysisOptions& options, PooledGroup& group) {
  const double m = options.bins_per_decade;
  const auto add = [&](const std::string& name, const std::string& unit,
                       const std::vector<double>& x) {
    try {
      group.densities.push_back({name, unit, logBinnedDensity(x, m)});
    } catch (const std::exception& error) {
      group.errors.push_back({"details[" + name + "]", error.what()});
    }
  };
  const auto raw = [](const std::vector<double>& rescaled, double scale) {
    std::vector<double> x(rescaled);
    for (double& value : x) value *= scale;
    return x;
  };
  const auto unit = [](const FiniteSizeScaling& scaling) {
    return scaling.gamma_sigma == 0.0 ? std::string("J")
                                      : "J (N/m)^-" + formatNumber(scaling.gamma_sigma);
  };
  if (pooled.has_energy) {
    add("energy_drop", "J", raw(pooled.energy, pooled.energy_scale));
    add("energy_drop_rescaled", unit(options.energy_scaling), pooled.energy);
  }
  if (pooled.has_kinetic) {
    add("kinetic_peak", "J", raw(pooled.kinetic, pooled.kinetic_scale));
    add("kinetic_peak_rescaled", unit(options.kinetic_scaling), pooled.kinetic);
  }
  // Stages A and B: each event before or after the stage split of its own run.
  for (const bool energy : {true, false}) {
    if (!(energy ? pooled.has_energy : pooled.has_kinetic)) continue;
    std::vector<double> stage_a, stage_b;
    bool all_split = true;
    for (std::size_t index : group.runs) {
      const RunReport& run = reports[index];
      if (!run.details || !run.sizes.has_strain) {
        all_split = false;
        break;
      }
      const std::vector<double>& x = energy ? run.sizes.energy : run.sizes.kinetic;
      const double scale = energy ? run.sizes.energy_scale : run.sizes.kinetic_scale;
      for (std::size_t i = 0; i < x.size(); ++i) {
        (run.sizes.strain[i] < run.details->stage_split ? stage_a : stage_b)
            .push_back(x[i] * scale);
      }
    }
    if (!all_split) continue;
    const std::string column = energy ? "energy_drop" : "kinetic_peak";
    add(column + "_stage_A", "J", stage_a);
    add(column + "_stage_B", "J", stage_b);
  }
}

} // namespace

PooledExponents poolExponents(const std::vector<RunReport>& reports,
                              const AnalysisOptions& options) {
  PooledExponents pooled;
  for (std::size_t index = 0; index < reports.size(); ++index) {
    const RunReport& run = reports[index];
    if (!run.sizes.rescaled) {
      const bool unreadable = !run.errors.empty() && run.errors.front().statistic == "file";
      pooled.not_pooled.push_back(
          {run.name, unreadable ? "the file could not be read"
                     : run.particles && run.confining_stress
                         ? "no events were analysed"
                         : "N or sigma_x is unknown, so its events cannot be rescaled"});
      continue;
    }
    PooledGroup* group = nullptr;
    for (PooledGroup& candidate : pooled.groups) {
      if (candidate.preset == run.preset &&
          sameConfigurationValue(candidate.particles, *run.particles) &&
          sameConfigurationValue(candidate.confining_stress, *run.confining_stress) &&
          sameRate(candidate.strain_rate, run.strain_rate)) {
        group = &candidate;
        break;
      }
    }
    if (!group) {
      pooled.groups.emplace_back();
      group = &pooled.groups.back();
      group->label = groupLabel(run);
      group->preset = run.preset;
      group->particles = *run.particles;
      group->confining_stress = *run.confining_stress;
      group->strain_rate = run.strain_rate;
      group->windows = sizeWindows(run.preset, run.confining_stress, options);
    }
    group->runs.push_back(index);
    group->events_per_run.push_back(run.events);
    group->events += run.events;
  }
  for (PooledGroup& group : pooled.groups) {
    if (group.runs.size() < 2) continue;
    std::vector<double> kappa, epsilon, gamma;
    for (std::size_t index : group.runs) {
      const RunReport& run = reports[index];
      if (run.kappa) kappa.push_back(run.kappa->truncated.exponent);
      if (run.epsilon) epsilon.push_back(run.epsilon->truncated.exponent);
      if (const auto& main = run.mainGamma(options)) gamma.push_back(main->exponent);
    }
    group.kappa_spread = spread(kappa);
    group.epsilon_spread = spread(epsilon);
    group.gamma_spread = spread(gamma);
    const EventSizes sizes = unionOfSizes(reports, group);
    group.fitted = true;
    group.exponents = fitSizeExponents(sizes, group.windows, options,
                                       "the pooled group (" + group.label + ", " +
                                           std::to_string(group.runs.size()) + " runs)",
                                       group.errors);
    if (options.details) pooledDensities(reports, sizes, options, group);
  }
  return pooled;
}

} // namespace gavel::analysis
