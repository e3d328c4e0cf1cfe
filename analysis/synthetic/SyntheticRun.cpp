#include "analysis/synthetic/SyntheticRun.hpp"

#include "analysis/Sampling.hpp"
#include "core/Error.hpp"
#include "core/Hdf5.hpp"
#include "core/RunFileSchema.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <vector>

namespace gavel::analysis {

namespace {

/// The values of one column of a group.
struct ColumnData {
  std::vector<double> values;
};

/// The columns of `table` (core/RunFileSchema.hpp) named in `columns`, with the schema's type,
/// unit and description; a name that is not in the table throws gavel::Error.
void writeColumns(hdf5::Group& group, const format::Table& table,
                  const std::vector<std::pair<std::string, ColumnData>>& columns) {
  for (const auto& [name, column] : columns) {
    const format::Column& schema = table.column(name);
    const std::string unit(schema.unit), description(schema.description);
    if (schema.type == format::ColumnType::Int64) {
      auto dataset = group.createColumn<std::int64_t>(name, unit, description);
      std::vector<std::int64_t> values(column.values.size());
      for (std::size_t i = 0; i < values.size(); ++i) {
        values[i] = static_cast<std::int64_t>(std::llround(column.values[i]));
      }
      dataset.append(values);
    } else {
      auto dataset = group.createColumn<double>(name, unit, description);
      dataset.append(column.values);
    }
  }
}

} // namespace

void writeSyntheticRun(const std::string& path, const SyntheticRunSpec& spec) {
  std::mt19937_64 generator(spec.seed);
  const double n_particles = spec.particles;
  const double sigma_x = spec.confining_stress;
  const double energy_scale = std::sqrt(n_particles) * std::pow(sigma_x, 1.85); // N^0.5 sigma^1.85
  const double kinetic_scale = std::pow(sigma_x, 1.5);
  const double kinetic_reference = std::pow(10.0, spec.kinetic_reference_log10) * kinetic_scale;
  const double pivot = std::pow(10.0, spec.energy_log10_pivot);
  const double energy_min = std::pow(10.0, spec.energy_log10_min);
  const double energy_max = std::pow(10.0, spec.energy_log10_max);
  const double mean_radius = 1e-3, density = 2650.0;    // m, kg/m^3
  const double mean_mass = density * M_PI * 1.01333e-6; // rho pi <r^2> [kg]
  const double area = n_particles * M_PI * 1.01333e-6 / (1.0 - spec.porosity);
  const double width = std::sqrt(area / 2.0), height = 2.0 * width;

  // Avalanche sizes, keeping only detected events (K >= 2 K_D, i.e. E_K max >= K_h = 3 K_D).
  std::vector<double> energy_drop, kinetic_peak, duration;
  while (energy_drop.size() < spec.events) {
    const double energy_rescaled =
        truncatedPowerLawQuantile(uniformOpen(generator), spec.kappa, energy_min, energy_max);
    const double kinetic_rescaled =
        std::pow(10.0, spec.kinetic_log10_at_pivot) *
        std::pow(energy_rescaled / pivot, spec.gamma) *
        std::pow(10.0, spec.kinetic_noise_decades * sampleNormal(generator));
    const double kinetic = kinetic_rescaled * kinetic_scale;
    if (kinetic < 2.0 * kinetic_reference) continue;
    energy_drop.push_back(energy_rescaled * energy_scale);
    kinetic_peak.push_back(kinetic);
    duration.push_back(spec.duration_at_pivot *
                       std::pow(energy_rescaled / pivot, spec.duration_exponent) *
                       std::pow(10.0, 0.1 * sampleNormal(generator)));
  }
  const std::vector<double> onsets =
      sampleWeibullRenewalTimes(spec.theta, spec.mean_interval, spec.events, generator);
  const std::size_t n = spec.events;
  ColumnData c_index, c_step, c_time, c_strain_y, c_strain_x, c_minus, c_plus, c_resume, c_sigma_x,
      c_duration, c_duration_stress, c_energy, c_stress_drop, c_kinetic, c_kinetic_max, c_reference,
      c_friction, c_damping, c_dissipation, c_work_x, c_work_x_relax, c_energy_squared,
      c_relaxation, c_coordination, c_rigidity, c_anisotropy, c_artefact;
  // Time series and stress path.
  ColumnData t_step, t_time, t_strain_x, t_strain_y, t_strain_v, t_stress_x, t_stress_y, t_porosity,
      t_elastic, t_kinetic, t_friction, t_damping, t_work_x, t_work_y, t_residual, t_coordination,
      t_coordination_mechanical, t_rigidity, t_anisotropy, t_driving;
  const auto deviator = [&spec](double eps) {
    return spec.critical_stress * -std::expm1(-eps / spec.strain_scale);
  };
  const double time_step = 1e-6; // s per step, for the step counter
  double time = 0.0, strain_previous = 0.0, stress_previous = sigma_x, elastic = 1.0;
  double friction_total = 0.0, damping_total = 0.0, work_x_total = 0.0, work_y_total = 0.0;
  bool write_rows = true; // false between the events of timeseries_event_stride
  const auto addRow = [&](double eps, double stress_y, double kinetic, bool driving) {
    if (!write_rows) return;
    t_step.values.push_back(std::floor(time / time_step));
    t_time.values.push_back(time);
    t_strain_y.values.push_back(eps);
    t_strain_x.values.push_back(-0.4 * eps);
    t_strain_v.values.push_back(0.6 * eps);
    t_stress_x.values.push_back(sigma_x * (1.0 + 1e-4 * sampleNormal(generator)));
    t_stress_y.values.push_back(stress_y);
    t_porosity.values.push_back(spec.porosity + 0.02 * -std::expm1(-eps / 0.02));
    t_elastic.values.push_back(elastic);
    t_kinetic.values.push_back(kinetic);
    t_friction.values.push_back(friction_total);
    t_damping.values.push_back(damping_total);
    t_work_x.values.push_back(work_x_total);
    t_work_y.values.push_back(work_y_total);
    t_residual.values.push_back(1e-9 * sampleNormal(generator));
    t_coordination.values.push_back(3.6 + 0.01 * sampleNormal(generator));
    t_coordination_mechanical.values.push_back(3.9 + 0.01 * sampleNormal(generator));
    t_rigidity.values.push_back((sigma_x + stress_y) / 1e9);
    t_anisotropy.values.push_back(0.2 * -std::expm1(-eps / 0.01));
    t_driving.values.push_back(driving ? 1.0 : 0.0);
  };
  addRow(0.0, sigma_x, kinetic_reference, true);
  const std::size_t stride = std::max<std::size_t>(spec.timeseries_event_stride, 1);
  for (std::size_t k = 0; k < n; ++k) {
    write_rows = k % stride == 0;
    const double eps = spec.strain_start + onsets[k];
    const double stress_drop =
        energy_drop[k] / (spec.energy_stress_coefficient * n_particles * std::pow(sigma_x, 0.85));
    const double minus = sigma_x + deviator(eps) + 0.5 * stress_drop;
    const double plus = minus - stress_drop;
    const double dissipation = energy_drop[k] * (1.25 + 0.05 * sampleNormal(generator));
    const double relaxation = 20.0 * duration[k];
    // Reloading rows during driving, from the last event's end to this onset.
    for (std::size_t r = 1; r <= spec.driving_rows_per_event; ++r) {
      const double f =
          static_cast<double>(r) / static_cast<double>(spec.driving_rows_per_event + 1);
      const double row_strain = strain_previous + f * (eps - strain_previous);
      time += (eps - strain_previous) / static_cast<double>(spec.driving_rows_per_event + 1) /
              spec.strain_rate;
      work_y_total += (stress_previous + f * (minus - stress_previous)) * area * 1e-6;
      addRow(row_strain, stress_previous + f * (minus - stress_previous), kinetic_reference, true);
    }
    time += (eps - strain_previous) / static_cast<double>(spec.driving_rows_per_event + 1) /
            spec.strain_rate;
    elastic += energy_drop[k];
    addRow(eps, minus, kinetic_reference, false); // onset
    c_index.values.push_back(static_cast<double>(k));
    c_step.values.push_back(std::floor(time / time_step));
    c_time.values.push_back(time);
    c_strain_y.values.push_back(eps);
    c_strain_x.values.push_back(-0.4 * eps);
    c_minus.values.push_back(minus);
    c_plus.values.push_back(plus);
    c_resume.values.push_back(plus + 0.05 * stress_drop);
    c_sigma_x.values.push_back(sigma_x * (1.0 + 1e-4 * sampleNormal(generator)));
    c_duration.values.push_back(duration[k]);
    c_duration_stress.values.push_back(duration[k] * (1.0 + 0.05 * uniformOpen(generator)));
    c_energy.values.push_back(energy_drop[k]);
    c_stress_drop.values.push_back(stress_drop);
    c_kinetic.values.push_back(kinetic_peak[k]);
    c_kinetic_max.values.push_back(kinetic_peak[k] + kinetic_reference);
    c_reference.values.push_back(kinetic_reference);
    c_friction.values.push_back(0.7 * dissipation);
    c_damping.values.push_back(0.3 * dissipation);
    c_dissipation.values.push_back(dissipation);
    c_work_x.values.push_back(0.8 * (dissipation - energy_drop[k]));
    c_work_x_relax.values.push_back(dissipation - energy_drop[k]);
    c_energy_squared.values.push_back(energy_drop[k] * energy_drop[k] / duration[k] *
                                      std::pow(10.0, 0.05 * sampleNormal(generator)));
    c_relaxation.values.push_back(relaxation);
    c_coordination.values.push_back(3.6 + 0.01 * sampleNormal(generator));
    c_rigidity.values.push_back((sigma_x + minus) / 1e9);
    c_anisotropy.values.push_back(0.2 * -std::expm1(-eps / 0.01));
    c_artefact.values.push_back(k < spec.restart_artefacts ? 1.0 : 0.0);
    // End of the avalanche (t0 + T) and resumption of driving (t_r).
    time += duration[k];
    elastic -= energy_drop[k];
    friction_total += 0.7 * dissipation;
    damping_total += 0.3 * dissipation;
    work_x_total += dissipation - energy_drop[k];
    addRow(eps, plus, kinetic_peak[k] + kinetic_reference, false);
    time += relaxation - duration[k];
    strain_previous = eps;
    stress_previous = plus;
  }
  for (std::size_t i = 0; i < std::min(spec.nan_energy_drops, n); ++i) {
    c_energy.values[(i * 7919) % n] = std::nan("");
  }

  hdf5::File file = hdf5::File::create(path);
  file.writeAttribute("format", std::string(format::kRunFormat));
  file.writeAttribute("format_version", format::kRunFormatVersion);
  file.writeAttribute("gavel_version", "synthetic");
  file.writeAttribute("git_commit", "unknown");
  file.writeAttribute("created", "1970-01-01T00:00:00Z");
  file.writeAttribute("backend", "synthetic");
  file.writeAttribute("preset", spec.preset);
  file.writeAttribute("seed", static_cast<std::int64_t>(spec.seed));
  file.writeStringDataset("config/toml",
                          "# synthetic run (gavel::analysis::writeSyntheticRun)\npreset = \"" +
                              spec.preset + "\"\nseed = " + std::to_string(spec.seed) + "\n",
                          "resolved configuration");
  hdf5::Group sample = file.createGroup("sample");
  sample.writeAttribute("N", static_cast<std::int64_t>(std::llround(n_particles)));
  sample.writeAttribute("porosity0", spec.porosity);
  sample.writeAttribute("friction_compaction", 0.1);
  sample.writeAttribute("width0", width);
  sample.writeAttribute("height0", height);
  sample.writeAttribute("mean_mass", mean_mass);
  if (spec.write_confining_stress) sample.writeAttribute("confining_stress", sigma_x);
  sample.writeAttribute("strain_rate", spec.strain_rate);
  {
    std::vector<double> radius(static_cast<std::size_t>(std::min(n_particles, 1e6)));
    for (double& r : radius) r = mean_radius * (0.8 + 0.4 * uniformOpen(generator));
    sample.writeDataset("radius", radius, "m", "disk radii");
  }
  hdf5::Group catalog = file.createGroup("catalog");
  writeColumns(catalog, format::kCatalog,
               {{"index", c_index},
                {"step0", c_step},
                {"time0", c_time},
                {"strain_y0", c_strain_y},
                {"strain_x0", c_strain_x},
                {"stress_y_minus", c_minus},
                {"stress_y_plus", c_plus},
                {"stress_y_resume", c_resume},
                {"stress_x0", c_sigma_x},
                {"duration", c_duration},
                {"duration_stress", c_duration_stress},
                {"energy_drop", c_energy},
                {"stress_drop", c_stress_drop},
                {"kinetic_peak", c_kinetic},
                {"kinetic_max", c_kinetic_max},
                {"kinetic_reference", c_reference},
                {"friction_dissipation", c_friction},
                {"damping_dissipation", c_damping},
                {"dissipation", c_dissipation},
                {"work_x", c_work_x},
                {"work_x_relax", c_work_x_relax},
                {"energy_drop_squared", c_energy_squared},
                {"relaxation_time", c_relaxation},
                {"coordination0", c_coordination},
                {"rigidity_ratio0", c_rigidity},
                {"anisotropy0", c_anisotropy},
                {"restart_artefact", c_artefact}});
  if (spec.extra_rows_one_column > 0) {
    auto column = catalog.openColumn<double>("energy_drop");
    column.append(std::vector<double>(spec.extra_rows_one_column, 1.0));
  }
  hdf5::Group timeseries = file.createGroup("timeseries");
  writeColumns(timeseries, format::kTimeseries,
               {{"step", t_step},
                {"time", t_time},
                {"strain_x", t_strain_x},
                {"strain_y", t_strain_y},
                {"strain_v", t_strain_v},
                {"stress_x", t_stress_x},
                {"stress_y", t_stress_y},
                {"porosity", t_porosity},
                {"elastic_energy", t_elastic},
                {"kinetic_energy", t_kinetic},
                {"friction_dissipation", t_friction},
                {"damping_dissipation", t_damping},
                {"work_x", t_work_x},
                {"work_y", t_work_y},
                {"energy_residual", t_residual},
                {"coordination", t_coordination},
                {"coordination_mechanical", t_coordination_mechanical},
                {"rigidity_ratio", t_rigidity},
                {"anisotropy", t_anisotropy},
                {"driving", t_driving}});
  // High-rate traces of the first avalanches (paper Fig. 3): E_K rises to K + K_D over T and
  // decays to K_r = 0.15 K_D at the relaxation time; U and sigma_y drop over T.
  for (std::size_t k = 0; k < std::min(spec.traces, n); ++k) {
    const double t0 = c_time.values[k], T = duration[k], relaxation = c_relaxation.values[k];
    const double before = 0.2 * relaxation;
    const double peak = kinetic_peak[k] + kinetic_reference;
    const double decay_rate = std::log(peak / (0.15 * kinetic_reference)) / (relaxation - T);
    ColumnData r_time, r_kinetic, r_elastic, r_friction, r_damping, r_work_x, r_work_y, r_stress,
        r_strain, r_driving;
    const double dissipated = c_dissipation.values[k];
    for (std::size_t r = 0; r < spec.trace_rows; ++r) {
      const double t = t0 - before +
                       (before + 1.2 * relaxation) * static_cast<double>(r) /
                           static_cast<double>(spec.trace_rows - 1);
      const double s = t - t0; // time since the onset
      const double rise = s <= 0 ? 0.0 : s >= T ? 1.0 : std::pow(std::sin(0.5 * M_PI * s / T), 2);
      double kinetic = kinetic_reference;
      if (s > 0 && s <= T) kinetic = kinetic_reference + kinetic_peak[k] * rise;
      if (s > T) kinetic = peak * std::exp(-decay_rate * (s - T));
      // Driving resumes at K_r = 0.15 K_D; E_K climbs back to its driving level K_D.
      if (s > relaxation) {
        kinetic =
            kinetic_reference * (1.0 - 0.85 * std::exp(-(s - relaxation) / (0.05 * relaxation)));
      }
      const double released = s <= 0 ? 0.0
                              : s >= relaxation
                                  ? 1.0
                                  : -std::expm1(-3.0 * s / relaxation) / -std::expm1(-3.0);
      const bool driving = s < 0 || s > relaxation;
      const double strain = c_strain_y.values[k] + (s < 0            ? s
                                                    : s > relaxation ? s - relaxation
                                                                     : 0.0) *
                                                       spec.strain_rate;
      r_time.values.push_back(t);
      r_kinetic.values.push_back(kinetic);
      r_elastic.values.push_back(elastic + energy_drop[k] * (1.0 - rise));
      r_friction.values.push_back(0.7 * dissipated * released);
      r_damping.values.push_back(0.3 * dissipated * released);
      r_work_x.values.push_back((dissipated - energy_drop[k]) * released);
      r_work_y.values.push_back(c_minus.values[k] * area * (strain - c_strain_y.values[k]));
      r_stress.values.push_back(c_minus.values[k] - c_stress_drop.values[k] * rise);
      r_strain.values.push_back(strain);
      r_driving.values.push_back(driving ? 1.0 : 0.0);
    }
    hdf5::Group trace = file.createGroup("traces/" + std::to_string(k));
    trace.writeAttribute("avalanche", static_cast<std::int64_t>(k));
    writeColumns(trace, format::kTraces,
                 {{"time", r_time},
                  {"kinetic_energy", r_kinetic},
                  {"elastic_energy", r_elastic},
                  {"friction_dissipation", r_friction},
                  {"damping_dissipation", r_damping},
                  {"work_x", r_work_x},
                  {"work_y", r_work_y},
                  {"stress_y", r_stress},
                  {"strain_y", r_strain},
                  {"driving", r_driving}});
  }
  file.flush();
}

SyntheticRunSpec syntheticPreset(const std::string& name) {
  struct Row {
    double particles, confining_stress, strain_rate, porosity;
    std::size_t events;
    double kappa, gamma, theta;
  };
  // Tables I and II of the paper; theta chosen to mimic the size trend of Fig. S6.
  static const std::map<std::string, Row> rows = {
      {"D20kSc5", {19520, 1e5, 2.3e-9, 0.156, 236, 1.49, 1.69, 1.0}},
      {"L20kSc5", {19353, 1e5, 2.3e-9, 0.190, 130, 1.77, 1.85, 1.0}},
      {"D5kSc5", {6374, 1e5, 2.4e-9, 0.159, 788, 1.71, 1.83, 0.75}},
      {"L5kSc5", {5504, 1e5, 2.4e-9, 0.192, 979, 1.60, 1.85, 0.75}},
      {"D2kSc5", {1593, 1e5, 1.3e-9, 0.165, 1684, 1.62, 1.95, 0.3}},
      {"D5kSc6", {6374, 1e6, 2.4e-9, 0.154, 396, 1.41, 1.65, 0.75}},
      {"D5kFc5", {6374, 1e5, 7.0e-9, 0.159, 1215, 1.46, 1.71, 0.75}},
      {"D5kFc6", {6374, 1e6, 7.0e-9, 0.154, 851, 1.32, 1.71, 0.75}},
      {"D5kFc7", {6374, 1e7, 7.0e-9, 0.120, 633, 1.08, 1.48, 0.75}}};
  const auto found = rows.find(name);
  if (found == rows.end()) {
    std::string known;
    for (const auto& [key, row] : rows) known += (known.empty() ? "" : ", ") + key;
    throw Error("gavel::analysis::syntheticPreset: unknown sample '" + name + "' (known: " + known +
                ")");
  }
  const Row& row = found->second;
  SyntheticRunSpec spec;
  spec.preset = name + "-synthetic";
  spec.particles = row.particles;
  spec.confining_stress = row.confining_stress;
  spec.strain_rate = row.strain_rate;
  spec.porosity = row.porosity;
  spec.events = row.events;
  spec.kappa = row.kappa;
  spec.gamma = row.gamma;
  spec.theta = row.theta;
  spec.mean_interval = 0.05 / static_cast<double>(row.events);
  spec.critical_stress = (name[0] == 'L' ? 1.6 : 1.9) * row.confining_stress;
  return spec;
}

} // namespace gavel::analysis
