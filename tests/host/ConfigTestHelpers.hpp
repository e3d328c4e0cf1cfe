#pragma once
/// \file ConfigTestHelpers.hpp
/// Helpers of the configuration tests. fieldDifferences() names every Config member by hand,
/// independently of the key table, so a member that the table forgets shows up as a
/// round-trip difference.
#include "core/Error.hpp"
#include "host/config/Config.hpp"
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

namespace gavel::host::test {

inline std::uint64_t bits(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}

/// The members that differ, doubles compared bitwise; preparation.confining_stress resolved.
inline std::vector<std::string> fieldDifferences(const Config& a, const Config& b) {
  std::vector<std::string> out;
  const auto real = [&](const char* name, double x, double y) {
    if (bits(x) != bits(y)) out.push_back(name);
  };
  const auto same = [&](const char* name, bool equal) {
    if (!equal) out.push_back(name);
  };
  same("run.preset", a.run.preset == b.run.preset);
  same("run.seed", a.run.seed == b.run.seed);
  same("run.backend", a.run.backend == b.run.backend);
  same("run.step_kernel", a.run.step_kernel == b.run.step_kernel);
  same("run.resident_teams", a.run.resident_teams == b.run.resident_teams);
  same("sample.particles", a.sample.particles == b.sample.particles);
  real("sample.radius_min", a.sample.radius_min, b.sample.radius_min);
  real("sample.radius_max", a.sample.radius_max, b.sample.radius_max);
  real("sample.mean_radius", a.sample.mean_radius, b.sample.mean_radius);
  real("sample.aspect_ratio", a.sample.aspect_ratio, b.sample.aspect_ratio);
  real("sample.porosity", a.sample.porosity, b.sample.porosity);
  same("sample.packing", a.sample.packing == b.sample.packing);
  real("sample.mean_mass_over_stiffness", a.sample.mean_mass_over_stiffness,
       b.sample.mean_mass_over_stiffness);
  real("contact.normal_stiffness", a.contact.normal_stiffness, b.contact.normal_stiffness);
  real("contact.tangential_stiffness", a.contact.tangential_stiffness,
       b.contact.tangential_stiffness);
  real("contact.wall_stiffness", a.contact.wall_stiffness, b.contact.wall_stiffness);
  real("contact.friction", a.contact.friction, b.contact.friction);
  real("damping.alpha", a.damping.alpha, b.damping.alpha);
  real("damping.alpha_preparation", a.damping.alpha_preparation, b.damping.alpha_preparation);
  real("timestep.safety", a.timestep.safety, b.timestep.safety);
  real("timestep.coordination", a.timestep.coordination, b.timestep.coordination);
  real("neighbor.skin", a.neighbor.skin, b.neighbor.skin);
  same("neighbor.capacity", a.neighbor.capacity == b.neighbor.capacity);
  same("neighbor.reorder", a.neighbor.reorder == b.neighbor.reorder);
  same("neighbor.batch_steps", a.neighbor.batch_steps == b.neighbor.batch_steps);
  real("preparation.confining_stress", a.preparationConfiningStress(),
       b.preparationConfiningStress());
  real("preparation.initial_scale", a.preparation.initial_scale, b.preparation.initial_scale);
  same("preparation.growth_interval",
       a.preparation.growth_interval == b.preparation.growth_interval);
  real("preparation.growth_fast", a.preparation.growth_fast, b.preparation.growth_fast);
  real("preparation.growth_slow", a.preparation.growth_slow, b.preparation.growth_slow);
  same("preparation.taps", a.preparation.taps == b.preparation.taps);
  real("preparation.tap_energy", a.preparation.tap_energy, b.preparation.tap_energy);
  same("preparation.friction",
       a.preparation.friction.has_value() == b.preparation.friction.has_value() &&
           (!a.preparation.friction ||
            bits(*a.preparation.friction) == bits(*b.preparation.friction)));
  real("preparation.friction_start", a.preparation.friction_start, b.preparation.friction_start);
  real("preparation.calibration_tolerance", a.preparation.calibration_tolerance,
       b.preparation.calibration_tolerance);
  same("preparation.calibration_iterations",
       a.preparation.calibration_iterations == b.preparation.calibration_iterations);
  real("preparation.stress_tolerance", a.preparation.stress_tolerance,
       b.preparation.stress_tolerance);
  real("preparation.unbalanced_tolerance", a.preparation.unbalanced_tolerance,
       b.preparation.unbalanced_tolerance);
  same("preparation.max_steps", a.preparation.max_steps == b.preparation.max_steps);
  real("loading.confining_stress", a.loading.confining_stress, b.loading.confining_stress);
  real("loading.strain_rate", a.loading.strain_rate, b.loading.strain_rate);
  real("loading.halt_factor", a.loading.halt_factor, b.loading.halt_factor);
  real("loading.resume_factor", a.loading.resume_factor, b.loading.resume_factor);
  real("loading.until_strain", a.loading.until_strain, b.loading.until_strain);
  same("loading.max_avalanches", a.loading.max_avalanches == b.loading.max_avalanches);
  real("loading.servo_gain", a.loading.servo_gain, b.loading.servo_gain);
  real("loading.servo_cap", a.loading.servo_cap, b.loading.servo_cap);
  real("loading.servo_search", a.loading.servo_search, b.loading.servo_search);
  same("loading.restart_window", a.loading.restart_window == b.loading.restart_window);
  same("loading.gate_energy", a.loading.gate_energy == b.loading.gate_energy);
  same("output.timeseries_interval", a.output.timeseries_interval == b.output.timeseries_interval);
  same("output.relaxation_interval", a.output.relaxation_interval == b.output.relaxation_interval);
  same("output.timeseries_relaxation_interval",
       a.output.timeseries_relaxation_interval == b.output.timeseries_relaxation_interval);
  same("output.traces", a.output.traces == b.output.traces);
  same("output.trace_stride", a.output.trace_stride == b.output.trace_stride);
  same("output.trace_before", a.output.trace_before == b.output.trace_before);
  {
    bool equal = a.output.snapshot_strains.size() == b.output.snapshot_strains.size();
    for (std::size_t i = 0; equal && i < a.output.snapshot_strains.size(); ++i)
      equal = bits(a.output.snapshot_strains[i]) == bits(b.output.snapshot_strains[i]);
    same("output.snapshot_strains", equal);
  }
  same("output.snapshot_intervals", a.output.snapshot_intervals == b.output.snapshot_intervals);
  real("output.checkpoint_interval", a.output.checkpoint_interval, b.output.checkpoint_interval);
  real("output.flush_interval", a.output.flush_interval, b.output.flush_interval);
  return out;
}

/// The number of members fieldDifferences() compares.
inline constexpr std::size_t field_count = 60;

/// The message of the gavel::Error that `action` throws, or "" when it throws none.
inline std::string errorOf(const std::function<void()>& action) {
  try {
    action();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

} // namespace gavel::host::test
