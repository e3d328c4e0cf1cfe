/// \file ConfigKeys.cpp
/// The key table: every configuration key with its type, unit, range, meaning and accessors.
/// Adding a key: add the member to its section struct in Config.hpp (unit in the comment) and one
/// line here; parsing, --set, validation, toToml(), equality and docs/configuration.md follow.
#include "host/config/ConfigKeys.hpp"
#include "core/Error.hpp"
#include "host/config/ConfigDetail.hpp"
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>

namespace gavel::host {

namespace {

using detail::KeyEntry;
using detail::Value;

KeyBound gt(double v) {
  return {v, false};
}
KeyBound ge(double v) {
  return {v, true};
}
KeyBound lt(double v) {
  return {v, false};
}
KeyBound le(double v) {
  return {v, true};
}
const std::optional<KeyBound> none;

KeyEntry makeEntry(std::string key, KeyKind kind, std::string unit, std::optional<KeyBound> lower,
                   std::optional<KeyBound> upper, std::string meaning) {
  KeyEntry entry;
  entry.info.key = std::move(key);
  entry.info.kind = kind;
  entry.info.unit = std::move(unit);
  entry.info.lower = lower;
  entry.info.upper = upper;
  entry.info.meaning = std::move(meaning);
  return entry;
}

template <typename S>
KeyEntry real(std::string key, S Config::*section, double S::*member, std::string unit,
              std::optional<KeyBound> lower, std::optional<KeyBound> upper, std::string meaning) {
  KeyEntry entry =
      makeEntry(std::move(key), KeyKind::Real, std::move(unit), lower, upper, std::move(meaning));
  entry.get = [section, member](const Config& c) -> Value { return (c.*section).*member; };
  entry.put = [section, member](Config& c, const Value& v) {
    (c.*section).*member = std::get<double>(v);
  };
  return entry;
}

template <typename S, typename I>
KeyEntry integer(std::string key, S Config::*section, I S::*member, std::string unit,
                 std::optional<KeyBound> lower, std::string meaning) {
  KeyEntry entry =
      makeEntry(std::move(key), KeyKind::Integer, std::move(unit), lower, none, std::move(meaning));
  entry.info.type_max = static_cast<double>(std::numeric_limits<I>::max());
  entry.get = [section, member](const Config& c) -> Value {
    return static_cast<std::int64_t>((c.*section).*member);
  };
  entry.put = [section, member](Config& c, const Value& v) {
    (c.*section).*member = static_cast<I>(std::get<std::int64_t>(v));
  };
  return entry;
}

template <typename S>
KeyEntry boolean(std::string key, S Config::*section, bool S::*member, std::string meaning) {
  KeyEntry entry = makeEntry(std::move(key), KeyKind::Boolean, "-", none, none, std::move(meaning));
  entry.get = [section, member](const Config& c) -> Value { return (c.*section).*member; };
  entry.put = [section, member](Config& c, const Value& v) {
    (c.*section).*member = std::get<bool>(v);
  };
  return entry;
}

template <typename S>
KeyEntry stringKey(std::string key, S Config::*section, std::string S::*member,
                   std::vector<std::string> choices, std::string meaning) {
  KeyEntry entry = makeEntry(std::move(key), KeyKind::String, "-", none, none, std::move(meaning));
  entry.info.choices = std::move(choices);
  entry.get = [section, member](const Config& c) -> Value { return (c.*section).*member; };
  entry.put = [section, member](Config& c, const Value& v) {
    (c.*section).*member = std::get<std::string>(v);
  };
  return entry;
}

template <typename S>
KeyEntry integerList(std::string key, S Config::*section, std::vector<std::int64_t> S::*member,
                     std::string unit, std::optional<KeyBound> lower, std::string meaning) {
  KeyEntry entry = makeEntry(std::move(key), KeyKind::IntegerList, std::move(unit), lower, none,
                             std::move(meaning));
  entry.info.type_max = static_cast<double>(std::numeric_limits<std::int64_t>::max());
  entry.get = [section, member](const Config& c) -> Value { return (c.*section).*member; };
  entry.put = [section, member](Config& c, const Value& v) {
    (c.*section).*member = std::get<std::vector<std::int64_t>>(v);
  };
  return entry;
}

template <typename S>
KeyEntry realList(std::string key, S Config::*section, std::vector<double> S::*member,
                  std::string unit, std::optional<KeyBound> lower, std::string meaning) {
  KeyEntry entry = makeEntry(std::move(key), KeyKind::RealList, std::move(unit), lower, none,
                             std::move(meaning));
  entry.get = [section, member](const Config& c) -> Value { return (c.*section).*member; };
  entry.put = [section, member](Config& c, const Value& v) {
    (c.*section).*member = std::get<std::vector<double>>(v);
  };
  return entry;
}

std::vector<KeyEntry> buildEntries() {
  std::vector<KeyEntry> e;
  // [run]
  e.push_back(stringKey("run.preset", &Config::run, &RunSection::preset, {},
                        "The preset this configuration started from (\"\" = none). In a file: "
                        "start from this preset, then apply the file's keys. Informational in a "
                        "run file; not settable with --set."));
  e.push_back(integer(
      "run.seed", &Config::run, &RunSection::seed, "-", ge(0),
      "Random seed of the sample generator (radii and placement, docs/method.md section 5.1)."));
  e.push_back(stringKey("run.backend", &Config::run, &RunSection::backend,
                        {"default", "serial", "openmp", "cuda"},
                        "Kokkos backend the run uses; \"default\" is Kokkos' default execution "
                        "space of the build."));
  e.push_back(stringKey("run.step_kernel", &Config::run, &RunSection::step_kernel,
                        {"auto", "launches", "resident"},
                        "How a batch of steps is launched: \"launches\" (per step the pair and "
                        "particle passes, then the controller), \"resident\" (one launch per "
                        "batch, one team per sample or on Cuda several: run.resident_teams, "
                        "kernels/ResidentStep.hpp) or \"auto\" "
                        "(\"resident\" on Serial, \"launches\" on OpenMP and Cuda: "
                        "host/System.hpp chooseStepPath). The same bits either way."));
  e.push_back(integer(
      "run.resident_teams", &Config::run, &RunSection::resident_teams, "1", ge(0),
      "Teams of the resident step per sample (kernels/ResidentStep.hpp): 0 chooses (Cuda: one "
      "per block of 128 pairs, at most one per SM; host backends and groups: 1), a number is "
      "taken as given: 1 on the host backends and in a group (gavel run --group), at most the "
      "card's SMs on Cuda, where the teams must all run at once. The same bits for every "
      "number."));
  // [sample]
  e.push_back(integer("sample.particles", &Config::sample, &SampleSection::particles, "1", ge(2),
                      "N, number of disks (Table I)."));
  e.push_back(real("sample.radius_min", &Config::sample, &SampleSection::radius_min, "m", gt(0),
                   none,
                   "r_min of the uniform radius distribution, final sizes (docs/method.md sections "
                   "0 and 5.1)."));
  e.push_back(real("sample.radius_max", &Config::sample, &SampleSection::radius_max, "m", gt(0),
                   none,
                   "r_max of the uniform radius distribution; must be >= "
                   "sample.radius_min (docs/method.md section 0: r_max/r_min = 1.5)."));
  e.push_back(
      real("sample.mean_radius", &Config::sample, &SampleSection::mean_radius, "m", gt(0), none,
           "<r>: radii are rescaled to exactly this mean after compaction "
           "(docs/method.md section 5.5); must lie in [sample.radius_min, sample.radius_max]."));
  e.push_back(real("sample.aspect_ratio", &Config::sample, &SampleSection::aspect_ratio, "1", gt(0),
                   none, "Box height / width (docs/method.md section 5.1)."));
  e.push_back(real("sample.porosity", &Config::sample, &SampleSection::porosity, "1", ge(0), lt(1),
                   "phi_0, target porosity after compaction (Table I); sets the box: "
                   "A = N pi <r^2> / (1 - phi_0)."));
  e.push_back(stringKey("sample.packing", &Config::sample, &SampleSection::packing,
                        {"dense", "loose"}, "Informational label of the packing (Table I D/L)."));
  e.push_back(real("sample.mean_mass_over_stiffness", &Config::sample,
                   &SampleSection::mean_mass_over_stiffness, "s^2", gt(0), none,
                   "<m>/k_n, density scaling (docs/method.md section 4.3): <m> = this k_n (1 s)^2, "
                   "PFC-like scaled time; S = strain_rate sqrt(this)."));
  // [contact]
  e.push_back(real("contact.normal_stiffness", &Config::contact, &ContactSection::normal_stiffness,
                   "N/m", gt(0), none,
                   "k_n, ball-ball normal contact stiffness (docs/method.md section 2)."));
  e.push_back(real("contact.tangential_stiffness", &Config::contact,
                   &ContactSection::tangential_stiffness, "N/m", gt(0), none,
                   "k_t, ball-ball tangential contact stiffness (docs/method.md section 2)."));
  e.push_back(real("contact.wall_stiffness", &Config::contact, &ContactSection::wall_stiffness,
                   "N/m", gt(0), none,
                   "k_n^bw, ball-wall normal stiffness (docs/method.md section 2.2)."));
  e.push_back(
      real("contact.friction", &Config::contact, &ContactSection::friction, "1", ge(0), none,
           "mu, Coulomb friction of the deviatoric stage (docs/method.md sections 0 and 5.5)."));
  // [damping]
  e.push_back(real("damping.alpha", &Config::damping, &DampingSection::alpha, "1", ge(0), lt(1),
                   "alpha, local damping of the deviatoric stage (docs/method.md section 3.1)."));
  e.push_back(real("damping.alpha_preparation", &Config::damping,
                   &DampingSection::alpha_preparation, "1", ge(0), lt(1),
                   "alpha during preparation (docs/method.md section 5.5)."));
  // [timestep]
  e.push_back(real("timestep.safety", &Config::timestep, &TimestepSection::safety, "1", gt(0),
                   le(1), "Safety factor of the critical timestep (docs/method.md section 4.1)."));
  e.push_back(real("timestep.coordination", &Config::timestep, &TimestepSection::coordination, "1",
                   gt(0), none,
                   "Coordination Z of the static timestep bound (docs/method.md section 4.1)."));
  // [neighbor]
  e.push_back(real("neighbor.skin", &Config::neighbor, &NeighborSection::skin, "m", gt(0), none,
                   "Verlet skin (docs/method.md section 10.2)."));
  e.push_back(integer("neighbor.capacity", &Config::neighbor, &NeighborSection::capacity, "slots",
                      ge(1), "Initial neighbour slots per particle; grown on overflow."));
  e.push_back(
      boolean("neighbor.reorder", &Config::neighbor, &NeighborSection::reorder,
              "Sort particles into cell order at list rebuilds (docs/method.md section 10.4)."));
  e.push_back(integer("neighbor.batch_steps", &Config::neighbor, &NeighborSection::batch_steps,
                      "steps", ge(1), "Steps between host synchronisations."));
  // [preparation]
  {
    KeyEntry sigma0 =
        makeEntry("preparation.confining_stress", KeyKind::Real, "N/m", gt(0), none,
                  "sigma_0, isotropic target stress of compaction (docs/method.md section 5.3); "
                  "the same as loading.confining_stress when not given.");
    sigma0.get = [](const Config& c) -> Value { return c.preparationConfiningStress(); };
    sigma0.put = [](Config& c, const Value& v) {
      c.preparation.confining_stress = std::get<double>(v);
    };
    e.push_back(std::move(sigma0));
  }
  e.push_back(
      real("preparation.initial_scale", &Config::preparation, &PreparationSection::initial_scale,
           "1", ge(1), none,
           "lambda_0: disks are placed with radii r_i / lambda_0 (docs/method.md section 5.2)."));
  e.push_back(integer("preparation.growth_interval", &Config::preparation,
                      &PreparationSection::growth_interval, "steps", ge(1),
                      "n_g, steps between radius multiplications (docs/method.md section 5.3)."));
  e.push_back(real("preparation.growth_fast", &Config::preparation,
                   &PreparationSection::growth_fast, "1", gt(0), none,
                   "g_fast: M_max - 1 = g_fast sigma_0 / k_n until sigma_0 is first reached "
                   "(docs/method.md section 5.3)."));
  e.push_back(real(
      "preparation.growth_slow", &Config::preparation, &PreparationSection::growth_slow, "1", gt(0),
      none, "g_slow: M_max - 1 = g_slow sigma_0 / k_n afterwards (docs/method.md section 5.3)."));
  e.push_back(integer(
      "preparation.taps", &Config::preparation, &PreparationSection::taps, "1", ge(0),
      "Taps once the inflation has settled (densification, our addition to "
      "docs/method.md section 5.4): each gives every disk the speed of preparation.tap_energy in "
      "a random direction, then the inflation goes on until it settles again."));
  e.push_back(real("preparation.tap_energy", &Config::preparation, &PreparationSection::tap_energy,
                   "1", gt(0), none,
                   "Kinetic energy of a tap per disk, in units of sigma_0 <r>^2 (the work of "
                   "the confining stress over one disk's cross-section, scale-free in sigma_0); "
                   "0.2 is 1000 times a contact's elastic energy at sigma_0 / k_n = 1e-4."));
  {
    KeyEntry friction =
        makeEntry("preparation.friction", KeyKind::RealOrCalibrate, "1", ge(0), none,
                  "mu_comp, compaction friction (docs/method.md section 5.4): a number, or "
                  "\"calibrate\" (bisection on mu_comp to hit sample.porosity).");
    friction.get = [](const Config& c) -> Value {
      if (c.preparation.friction) return *c.preparation.friction;
      return std::string("calibrate");
    };
    friction.put = [](Config& c, const Value& v) {
      if (std::holds_alternative<double>(v))
        c.preparation.friction = std::get<double>(v);
      else
        c.preparation.friction.reset();
    };
    e.push_back(std::move(friction));
  }
  e.push_back(real("preparation.friction_start", &Config::preparation,
                   &PreparationSection::friction_start, "1", ge(0), none,
                   "First guess of mu_comp for the calibration (docs/method.md section 5.4)."));
  e.push_back(real(
      "preparation.calibration_tolerance", &Config::preparation,
      &PreparationSection::calibration_tolerance, "1", gt(0), none,
      "Porosity tolerance of the friction calibration (docs/method.md section 5.4: +-0.003)."));
  e.push_back(integer("preparation.calibration_iterations", &Config::preparation,
                      &PreparationSection::calibration_iterations, "1", ge(1),
                      "Most preparations the friction calibration tries."));
  e.push_back(real("preparation.stress_tolerance", &Config::preparation,
                   &PreparationSection::stress_tolerance, "1", gt(0), none,
                   "Stop criterion |sigma_wall - sigma_0| / sigma_0 on all walls (docs/method.md "
                   "section 5.3)."));
  e.push_back(
      real("preparation.unbalanced_tolerance", &Config::preparation,
           &PreparationSection::unbalanced_tolerance, "1", gt(0), none,
           "Stop criterion on the unbalanced-force ratio R_u (docs/method.md section 5.3)."));
  e.push_back(integer("preparation.max_steps", &Config::preparation, &PreparationSection::max_steps,
                      "steps", ge(1), "Safety cap on the steps of each preparation stage."));
  // [loading]
  e.push_back(real(
      "loading.confining_stress", &Config::loading, &LoadingSection::confining_stress, "N/m", gt(0),
      none, "sigma_x, lateral stress held by the servo (Table I; docs/method.md section 6.2)."));
  e.push_back(real(
      "loading.strain_rate", &Config::loading, &LoadingSection::strain_rate, "1/s", gt(0), none,
      "eps_dot_y per scaled second (Table I; docs/method.md section 4.3): platens move at "
      "+-strain_rate h_0 / 2."));
  e.push_back(real("loading.halt_factor", &Config::loading, &LoadingSection::halt_factor, "1",
                   gt(0), none,
                   "K_h / K_D: driving halts when E_K >= K_h (docs/method.md section 8.1)."));
  e.push_back(real(
      "loading.resume_factor", &Config::loading, &LoadingSection::resume_factor, "1", gt(0), none,
      "K_r / K_D: driving resumes when E_K < K_r (docs/method.md section 8.1); must be < "
      "loading.halt_factor."));
  e.push_back(real("loading.until_strain", &Config::loading, &LoadingSection::until_strain, "1",
                   gt(0), lt(1), "The run stops when eps_y reaches this strain."));
  e.push_back(integer("loading.max_avalanches", &Config::loading, &LoadingSection::max_avalanches,
                      "1", ge(0), "The run stops after this many avalanches; 0 = no limit."));
  e.push_back(real("loading.servo_gain", &Config::loading, &LoadingSection::servo_gain, "1", gt(0),
                   le(1), "alpha of the per-wall servo gain (docs/method.md section 6.2)."));
  e.push_back(
      real("loading.servo_cap", &Config::loading, &LoadingSection::servo_cap, "1", gt(0), none,
           "Servo safety cap: |v_w| dt <= servo_cap delta_ref (docs/method.md section 6.2)."));
  e.push_back(real("loading.servo_search", &Config::loading, &LoadingSection::servo_search, "1",
                   gt(0), none,
                   "Inward step per step of a wall without contact, in delta_ref (docs/method.md "
                   "section 6.2)."));
  e.push_back(integer("loading.restart_window", &Config::loading, &LoadingSection::restart_window,
                      "steps", ge(0),
                      "Avalanches within this many steps of a restart with DeltaU <= 0 are "
                      "flagged as possible restart artefacts (docs/method.md section 8.2)."));
  e.push_back(stringKey(
      "loading.gate_energy", &Config::loading, &LoadingSection::gate_energy, {"network", "total"},
      "Kinetic energy the gate compares with K_h and K_r (docs/method.md section 8.2): "
      "\"network\" sums the disks that touch a disk or a wall at the step; "
      "\"total\" all disks (the paper's E_K). Rattlers in free flight feel no "
      "local damping, so under \"total\" their energy alone can hold E_K above "
      "K_r for 1e5 steps and more; the energy balance always uses all disks."));
  // [output]
  e.push_back(integer("output.timeseries_interval", &Config::output,
                      &OutputSection::timeseries_interval, "steps", ge(1),
                      "Time-series row interval while driving (docs/method.md section 8.3)."));
  e.push_back(integer(
      "output.relaxation_interval", &Config::output, &OutputSection::relaxation_interval, "steps",
      ge(1), "n_s, sampling interval while relaxing: T, dU/dt (docs/method.md section 8.3)."));
  e.push_back(integer("output.timeseries_relaxation_interval", &Config::output,
                      &OutputSection::timeseries_relaxation_interval, "steps", ge(1),
                      "Time-series row interval while the driving is halted (relaxations); "
                      "onsets and resumes always get a row. The catalog is measured from every "
                      "step and does not depend on it; 10 gives a row every n_s, as before."));
  e.push_back(integerList("output.traces", &Config::output, &OutputSection::traces, "1", ge(0),
                          "Avalanche indices that get a high-rate trace (/traces/<k>)."));
  e.push_back(integer("output.trace_stride", &Config::output, &OutputSection::trace_stride, "steps",
                      ge(1), "Steps between trace samples."));
  e.push_back(integer("output.trace_before", &Config::output, &OutputSection::trace_before, "steps",
                      ge(0), "Trace steps recorded before an onset."));
  e.push_back(realList("output.snapshot_strains", &Config::output, &OutputSection::snapshot_strains,
                       "1", ge(0),
                       "Strains eps_y at which particle snapshots are written (/snapshots); "
                       "each in [0, loading.until_strain]. When not empty it replaces the "
                       "schedule of output.snapshot_intervals."));
  e.push_back(integer("output.snapshot_intervals", &Config::output,
                      &OutputSection::snapshot_intervals, "1", ge(0),
                      "Without output.snapshot_strains: n + 1 snapshots at eps_y = k "
                      "loading.until_strain / n, k = 0..n (10: every 10 % of the loading); 0: "
                      "none. A snapshot is taken at the first time-series row step (a multiple "
                      "of output.timeseries_interval) at which the platens drive and eps_y has "
                      "reached its strain, or at the run's last step if that comes first; "
                      "strains reached together share one (docs/runs.md)."));
  e.push_back(real("output.checkpoint_interval", &Config::output,
                   &OutputSection::checkpoint_interval, "s", gt(0), none,
                   "Wall-clock time between checkpoints."));
  e.push_back(real("output.flush_interval", &Config::output, &OutputSection::flush_interval, "s",
                   gt(0), none, "Wall-clock time between run-file flushes."));

  // Defaults as documented, from the same defaults() the code starts from.
  const Config defaults = Config::defaults();
  for (auto& entry : e) {
    const std::string& key = entry.info.key;
    if (key == "sample.particles" || key == "sample.porosity" ||
        key == "loading.confining_stress" || key == "loading.strain_rate" ||
        key == "loading.until_strain") {
      entry.info.required = true;
      entry.info.default_text = "required";
    } else if (key == "preparation.confining_stress") {
      entry.info.default_text = "= loading.confining_stress";
    } else {
      entry.info.default_text = detail::formatValue(entry.get(defaults));
    }
  }
  return e;
}

std::string boundText(double value) {
  return formatReal(value);
}

/// "> 0", ">= 2", "in (0, 1]", "<= 1", or "" without bounds.
std::string rangeText(const KeyInfo& info) {
  if (info.lower && info.upper)
    return "in " + std::string(info.lower->inclusive ? "[" : "(") + boundText(info.lower->value) +
           ", " + boundText(info.upper->value) + (info.upper->inclusive ? "]" : ")");
  if (info.lower) return (info.lower->inclusive ? ">= " : "> ") + boundText(info.lower->value);
  if (info.upper) return (info.upper->inclusive ? "<= " : "< ") + boundText(info.upper->value);
  return "";
}

bool inRange(const KeyInfo& info, double v) {
  if (info.lower && !(info.lower->inclusive ? v >= info.lower->value : v > info.lower->value))
    return false;
  if (info.upper && !(info.upper->inclusive ? v <= info.upper->value : v < info.upper->value))
    return false;
  return true;
}

std::size_t editDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const std::size_t cost = (a[i - 1] == b[j - 1]) ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
      diagonal = up;
    }
  }
  return row[b.size()];
}

std::string lowercase(std::string text) {
  for (auto& ch : text)
    if (ch >= 'A' && ch <= 'Z') ch = static_cast<char>(ch - 'A' + 'a');
  return text;
}

} // namespace

std::string KeyInfo::expectation() const {
  const std::string range = rangeText(*this);
  const std::string suffix = range.empty() ? "" : " " + range;
  switch (kind) {
  case KeyKind::Real:
    return "a number" + suffix;
  case KeyKind::Integer:
    return "an integer" + suffix;
  case KeyKind::Boolean:
    return "true or false";
  case KeyKind::String: {
    if (choices.empty()) return "a string";
    std::string text = "one of ";
    for (std::size_t i = 0; i < choices.size(); ++i)
      text += (i ? ", " : "") + quotedString(choices[i]);
    return text;
  }
  case KeyKind::IntegerList:
    return "an array of increasing integers" + suffix;
  case KeyKind::RealList:
    return "an array of increasing numbers" + suffix;
  case KeyKind::RealOrCalibrate:
    return "a number" + suffix + " or \"calibrate\"";
  }
  return "";
}

const std::vector<KeyInfo>& configKeys() {
  static const std::vector<KeyInfo> keys = [] {
    std::vector<KeyInfo> k;
    for (const auto& entry : detail::keyEntries()) k.push_back(entry.info);
    return k;
  }();
  return keys;
}

const KeyInfo* findKey(const std::string& key) {
  const detail::KeyEntry* entry = detail::findEntry(key);
  return entry ? &entry->info : nullptr;
}

std::vector<std::string> configSections() {
  std::vector<std::string> sections;
  for (const auto& info : configKeys())
    if (sections.empty() || sections.back() != info.section()) sections.push_back(info.section());
  return sections;
}

std::string formatReal(double value, bool toml) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  std::string text(buffer.data(), result.ptr);
  // "1e+09" -> "1e9", "2.4e-09" -> "2.4e-9"
  const auto e = text.find('e');
  if (e != std::string::npos) {
    std::string mantissa = text.substr(0, e);
    std::string exponent = text.substr(e + 1);
    std::string sign;
    if (!exponent.empty() && (exponent[0] == '+' || exponent[0] == '-')) {
      if (exponent[0] == '-') sign = "-";
      exponent.erase(0, 1);
    }
    while (exponent.size() > 1 && exponent[0] == '0') exponent.erase(0, 1);
    text = mantissa + "e" + sign + exponent;
  } else if (toml && text.find('.') == std::string::npos) {
    text += ".0";
  }
  return text;
}

namespace detail {

const std::vector<KeyEntry>& keyEntries() {
  static const std::vector<KeyEntry> entries = buildEntries();
  return entries;
}

const KeyEntry* findEntry(const std::string& key) {
  for (const auto& entry : keyEntries())
    if (entry.info.key == key) return &entry;
  return nullptr;
}

std::string formatValue(const Value& value) {
  struct Visitor {
    std::string operator()(bool v) const { return v ? "true" : "false"; }
    std::string operator()(std::int64_t v) const { return std::to_string(v); }
    std::string operator()(double v) const { return formatReal(v, true); }
    std::string operator()(const std::string& v) const { return quotedString(v); }
    std::string operator()(const std::vector<std::int64_t>& v) const {
      std::string text = "[";
      for (std::size_t i = 0; i < v.size(); ++i) text += (i ? ", " : "") + std::to_string(v[i]);
      return text + "]";
    }
    std::string operator()(const std::vector<double>& v) const {
      std::string text = "[";
      for (std::size_t i = 0; i < v.size(); ++i) text += (i ? ", " : "") + formatReal(v[i], true);
      return text + "]";
    }
  };
  return std::visit(Visitor{}, value);
}

std::string clipped(const std::string& text) {
  constexpr std::size_t kept = 200;
  if (text.size() <= kept) return text;
  std::size_t cut = kept;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xC0) == 0x80) --cut; // UTF-8
  return text.substr(0, cut) + "... (" + std::to_string(text.size()) + " characters in all)";
}

std::optional<std::string> rangeProblem(const KeyInfo& info, const Value& value) {
  const auto problem = [&](const std::string& expectation) {
    return "must be " + expectation + ", got " + clipped(formatValue(value));
  };
  switch (info.kind) {
  case KeyKind::Real: {
    const double v = std::get<double>(value);
    if (!std::isfinite(v) || !inRange(info, v)) return problem(info.expectation());
    return std::nullopt;
  }
  case KeyKind::RealOrCalibrate: {
    if (std::holds_alternative<std::string>(value)) return std::nullopt; // "calibrate"
    const double v = std::get<double>(value);
    if (!std::isfinite(v) || !inRange(info, v)) return problem(info.expectation());
    return std::nullopt;
  }
  case KeyKind::Integer: {
    const auto v = static_cast<double>(std::get<std::int64_t>(value));
    if (!inRange(info, v)) return problem(info.expectation());
    if (info.type_max && v > *info.type_max)
      return problem(info.expectation() +
                     " and <= " + std::to_string(static_cast<std::int64_t>(*info.type_max)));
    return std::nullopt;
  }
  case KeyKind::Boolean:
    return std::nullopt;
  case KeyKind::String: {
    const auto& v = std::get<std::string>(value);
    if (!info.choices.empty() &&
        std::find(info.choices.begin(), info.choices.end(), v) == info.choices.end())
      return problem(info.expectation());
    return std::nullopt;
  }
  case KeyKind::IntegerList: {
    const auto& v = std::get<std::vector<std::int64_t>>(value);
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!inRange(info, static_cast<double>(v[i])) || (i > 0 && v[i] <= v[i - 1]))
        return problem(info.expectation());
    return std::nullopt;
  }
  case KeyKind::RealList: {
    const auto& v = std::get<std::vector<double>>(value);
    for (std::size_t i = 0; i < v.size(); ++i)
      if (!std::isfinite(v[i]) || !inRange(info, v[i]) || (i > 0 && !(v[i] > v[i - 1])))
        return problem(info.expectation());
    return std::nullopt;
  }
  }
  return std::nullopt;
}

bool sameValue(const Value& a, const Value& b) {
  if (a.index() != b.index()) return false;
  const auto bits = [](double x) {
    std::uint64_t u;
    std::memcpy(&u, &x, sizeof u);
    return u;
  };
  if (const auto* x = std::get_if<double>(&a)) return bits(*x) == bits(std::get<double>(b));
  if (const auto* x = std::get_if<std::vector<double>>(&a)) {
    const auto& y = std::get<std::vector<double>>(b);
    if (x->size() != y.size()) return false;
    for (std::size_t i = 0; i < x->size(); ++i)
      if (bits((*x)[i]) != bits(y[i])) return false;
    return true;
  }
  return a == b;
}

std::string suggestKey(const std::string& unknown) {
  // The nearest full key by edit distance, accepted within about a third of its length; else a
  // key with the same name in another section ("friction" -> "contact.friction").
  if (unknown.size() > 100) return ""; // no key is that long; the edit distance would be slow
  const std::string probe = lowercase(unknown);
  std::string best;
  std::size_t best_distance = std::numeric_limits<std::size_t>::max();
  for (const auto& info : configKeys()) {
    const std::size_t d = editDistance(probe, info.key);
    if (d < best_distance) {
      best_distance = d;
      best = info.key;
    }
  }
  if (!best.empty() && best_distance <= std::max<std::size_t>(2, best.size() / 4)) return best;
  const std::string name =
      probe.substr(probe.rfind('.') == std::string::npos ? 0 : probe.rfind('.') + 1);
  std::vector<std::string> same_name;
  for (const auto& info : configKeys())
    if (info.name() == name) same_name.push_back(info.key);
  if (same_name.empty()) return "";
  std::string text = same_name[0];
  for (std::size_t i = 1; i < same_name.size(); ++i) text += "' or '" + same_name[i];
  return text;
}

} // namespace detail

// ---------------------------------------------------------------------------------------------
// docs/configuration.md

namespace {

std::string kindText(KeyKind kind) {
  switch (kind) {
  case KeyKind::Real:
    return "real";
  case KeyKind::Integer:
    return "integer";
  case KeyKind::Boolean:
    return "bool";
  case KeyKind::String:
    return "string";
  case KeyKind::IntegerList:
    return "integer array";
  case KeyKind::RealList:
    return "real array";
  case KeyKind::RealOrCalibrate:
    return "real or \"calibrate\"";
  }
  return "";
}

std::string markdownCell(std::string text) {
  std::string out;
  for (const char ch : text) {
    if (ch == '|')
      out += "\\|";
    else if (ch == '<')
      out += "\\<"; // "<r>" would read as an HTML tag
    else
      out += ch;
  }
  return out;
}

std::string sectionIntro(const std::string& section) {
  if (section == "run") return "What the run is and where it runs.";
  if (section == "sample") return "The disks and the box (docs/method.md sections 0, 4.3 and 5.1).";
  if (section == "contact") return "The linear contact law (docs/method.md section 2).";
  if (section == "damping") return "Local (Cundall) damping (docs/method.md section 3.1).";
  if (section == "timestep") return "The critical-timestep rule (docs/method.md section 4.1).";
  if (section == "neighbor") return "Verlet lists and host batching (docs/method.md section 10).";
  if (section == "preparation")
    return "Placement, radius inflation, compaction friction and equilibration (docs/method.md "
           "section 5).";
  if (section == "loading")
    return "The deviatoric stage: servo, driving and the kinetic-energy gate (docs/method.md "
           "sections 6 and 8).";
  if (section == "output") return "What the run file receives and how often (docs/format.md).";
  return "";
}

std::string rangeCell(const KeyInfo& info) {
  switch (info.kind) {
  case KeyKind::Boolean:
    return "true, false";
  case KeyKind::String: {
    if (info.choices.empty()) return "any";
    std::string text;
    for (std::size_t i = 0; i < info.choices.size(); ++i)
      text += (i ? ", " : "") + quotedString(info.choices[i]);
    return text;
  }
  case KeyKind::IntegerList:
  case KeyKind::RealList:
    return "each " + rangeText(info) + ", increasing";
  case KeyKind::RealOrCalibrate:
    return rangeText(info) + " or \"calibrate\"";
  default:
    return rangeText(info);
  }
}

} // namespace

std::string configReferenceMarkdown() {
  std::ostringstream out;
  for (const auto& section : configSections()) {
    out << "### [" << section << "]\n\n" << sectionIntro(section) << "\n\n";
    out << "| key | type | unit | default | allowed | meaning |\n";
    out << "|---|---|---|---|---|---|\n";
    for (const auto& info : configKeys()) {
      if (info.section() != section) continue;
      out << "| `" << info.key << "` | " << markdownCell(kindText(info.kind)) << " | " << info.unit
          << " | " << markdownCell(info.default_text) << " | " << markdownCell(rangeCell(info))
          << " | " << markdownCell(info.meaning) << " |\n";
    }
    out << "\n";
  }
  out << "### Presets\n\n" << formatPresetTableMarkdown();
  return out.str();
}

std::string replaceGeneratedReference(const std::string& document) {
  const std::string begin = reference_begin_marker;
  const std::string end = reference_end_marker;
  const auto first = document.find(begin);
  const auto last = document.find(end);
  if (first == std::string::npos || last == std::string::npos || last < first)
    throw Error("gavel_config_reference: the document lacks the markers '" + begin + "' and '" +
                end + "'");
  return document.substr(0, first + begin.size()) + "\n\n" + configReferenceMarkdown() + "\n" +
         document.substr(last);
}

} // namespace gavel::host
