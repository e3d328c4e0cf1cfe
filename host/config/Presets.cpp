/// \file Presets.cpp
/// Built-in presets: the nine samples of the paper's Table I, three of our own at N = 1593 for the
/// pressure series (D2kFc5, D2kFc6, D2kFc7: not in the paper), a loose sample beside D2kFc5
/// (L2kFc5, not in the paper), `demo` and `ci`. Every preset is
/// defaults() with the values of one row below; change a preset here.
#include "core/Error.hpp"
#include "host/config/Config.hpp"
#include "host/config/ConfigDetail.hpp"
#include "host/config/ConfigKeys.hpp"
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <sstream>

namespace gavel::host {

namespace {

/// "calibrate" in the friction column.
const std::optional<double> calibrate;

struct PresetRow {
  const char* name;
  std::int64_t particles;         ///< N [1]
  double confining_stress;        ///< sigma_x = sigma_0 [N/m]
  double strain_rate;             ///< eps_dot_y per scaled second [1/s]
  double porosity;                ///< phi_0 target [1]
  const char* packing;            ///< "dense" | "loose"
  double until_strain;            ///< [1]
  std::optional<double> friction; ///< mu_comp [1], or calibrate
  double friction_start;          ///< first guess of the calibration [1]
  int taps;                       ///< preparation.taps (densification of dense samples) [1]
  const char* description;
};

// until_strain = 0.1 for the Table I samples is our choice (the paper's catalogs span several
// percent of axial strain). The compaction frictions are calibrated from 0 (dense) and 0.6
// (loose) until calibrated numbers replace them. demo and ci compact without friction and no
// calibration (speed); their driving keeps S <= 5e-8, where the proportional servo's steady
// error (proportional to S) stays below 1e-3.
// Dense Table I samples are tapped after the frictionless inflation (preparation.taps, at the
// default tap_energy): without taps, mu_comp = 0 compacts D2kSc5 to porosity 0.172 against the
// paper's 0.165 (the layer along the flat walls is looser than the bulk, which is at 0.160);
// ten taps give 0.1676, twenty no more (docs/method-notes.md). Loose samples are not tapped.
constexpr int kDenseTaps = 10;

// clang-format off
const PresetRow preset_rows[] = {
  // name       N      sigma_x  rate    phi_0  packing  until  friction   start taps
  {"D20kSc5", 19520, 1.0e5, 2.3e-9, 0.156, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "Table I: dense, ~20k disks, sigma_x = 1e5 N/m, slow driving"},
  {"L20kSc5", 19353, 1.0e5, 2.3e-9, 0.190, "loose", 0.1, calibrate, 0.6, 0,
   "Table I: loose, ~20k disks, sigma_x = 1e5 N/m, slow driving"},
  {"D5kSc5",  6374,  1.0e5, 2.4e-9, 0.159, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "Table I: dense, ~6k disks, sigma_x = 1e5 N/m, slow driving (the reference sample)"},
  {"L5kSc5",  5504,  1.0e5, 2.4e-9, 0.192, "loose", 0.1, calibrate, 0.6, 0,
   "Table I: loose, ~5k disks, sigma_x = 1e5 N/m, slow driving"},
  {"D2kSc5",  1593,  1.0e5, 1.3e-9, 0.165, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "Table I: dense, ~2k disks, sigma_x = 1e5 N/m, slow driving"},
  {"D5kSc6",  6374,  1.0e6, 2.4e-9, 0.154, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "Table I: dense, ~6k disks, sigma_x = 1e6 N/m, slow driving"},
  {"D5kFc5",  6374,  1.0e5, 7.0e-9, 0.159, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "Table I: dense, ~6k disks, sigma_x = 1e5 N/m, fast driving"},
  {"D5kFc6",  6374,  1.0e6, 7.0e-9, 0.154, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "Table I: dense, ~6k disks, sigma_x = 1e6 N/m, fast driving"},
  {"D5kFc7",  6374,  1.0e7, 7.0e-9, 0.120, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "Table I: dense, ~6k disks, sigma_x = 1e7 N/m, fast driving"},
  // Not in the paper: D2kSc5's sample (N, packing, preparation) driven at the Fc rate under the
  // three confining stresses of the D5kFc series, so that the pressure trend of the exponents
  // can be measured at N = 1593 as well. The target porosities follow the D5kFc series' fall
  // with sigma_x (0.159 -> 0.154 -> 0.120), shifted to D2kSc5's 0.165.
  {"D2kFc5",  1593,  1.0e5, 7.0e-9, 0.165, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "not in the paper: D2kSc5's sample at the fast rate, sigma_x = 1e5 N/m"},
  {"D2kFc6",  1593,  1.0e6, 7.0e-9, 0.160, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "not in the paper: D2kSc5's sample at the fast rate, sigma_x = 1e6 N/m"},
  {"D2kFc7",  1593,  1.0e7, 7.0e-9, 0.126, "dense", 0.1, calibrate, 0.0, kDenseTaps,
   "not in the paper: D2kSc5's sample at the fast rate, sigma_x = 1e7 N/m"},
  // Not in the paper: a loose sample beside D2kFc5 (the same N, sigma_x and rate), for the
  // dense-loose contrast of the paper's Fig. 1 at N = 1593. The target is L5kSc5's 0.192 shifted
  // by D2kSc5 - D5kSc5 = +0.006, as the dense series is; compacted with friction, not tapped.
  {"L2kFc5",  1593,  1.0e5, 7.0e-9, 0.198, "loose", 0.1, calibrate, 0.6, 0,
   "not in the paper: a loose sample beside D2kFc5 (same N, sigma_x and rate), for Fig. 1"},
  {"demo",    400,   1.0e5, 2.0e-8, 0.165, "dense", 0.03,  0.0,     0.0, 0,
   "small dense sample: hundreds of avalanches in a few minutes on a laptop"},
  {"ci",      200,   1.0e5, 8.0e-9, 0.17,  "dense", 0.005, 0.0,     0.0, 0,
   "tiny sample for continuous integration: a run in seconds"},
};
// clang-format on

Config fromRow(const PresetRow& row) {
  Config config = Config::defaults();
  config.run.preset = row.name;
  config.sample.particles = row.particles;
  config.sample.porosity = row.porosity;
  config.sample.packing = row.packing;
  config.loading.confining_stress = row.confining_stress;
  config.loading.strain_rate = row.strain_rate;
  config.loading.until_strain = row.until_strain;
  config.preparation.friction = row.friction;
  config.preparation.friction_start = row.friction_start;
  config.preparation.taps = row.taps;
  return config;
}

/// `digits` significant digits, written like formatReal ("6e-9", "1.75e-8").
std::string significant(double x, int digits) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.*e", digits - 1, x);
  return formatReal(std::strtod(buffer, nullptr));
}

struct PresetColumns {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

PresetColumns presetColumns() {
  PresetColumns table;
  table.header = {"name",    "N", "sigma_x [N/m]", "strain rate [1/s]", "phi_0", "packing",
                  "mu_comp", "S", "description"};
  for (const auto& p : presets()) {
    const Config& c = p.config;
    table.rows.push_back(
        {p.name, std::to_string(c.sample.particles), formatReal(c.loading.confining_stress),
         formatReal(c.loading.strain_rate), formatReal(c.sample.porosity), c.sample.packing,
         c.preparation.friction ? formatReal(*c.preparation.friction) : std::string("calibrate"),
         significant(c.scaledStrainRate(), 3), p.description});
  }
  return table;
}

} // namespace

namespace detail {

const std::vector<PresetInfo>& presetTable() {
  static const std::vector<PresetInfo> table = [] {
    std::vector<PresetInfo> list;
    for (const auto& row : preset_rows) list.push_back({row.name, row.description, fromRow(row)});
    return list;
  }();
  return table;
}

} // namespace detail

std::vector<PresetInfo> presets() {
  return detail::presetTable();
}

std::vector<std::string> presetNames() {
  std::vector<std::string> names;
  for (const auto& p : detail::presetTable()) names.push_back(p.name);
  return names;
}

bool isPreset(const std::string& name) {
  const auto& table = detail::presetTable();
  return std::any_of(table.begin(), table.end(),
                     [&](const PresetInfo& p) { return p.name == name; });
}

Config preset(const std::string& name) {
  for (const auto& p : detail::presetTable())
    if (p.name == name) return p.config;
  std::string names;
  for (const auto& p : detail::presetTable()) names += (names.empty() ? "" : ", ") + p.name;
  throw Error("gavel::Config: unknown preset '" + name + "' (presets: " + names + ")");
}

std::string formatPresetTable() {
  const PresetColumns table = presetColumns();
  std::vector<std::size_t> width(table.header.size());
  for (std::size_t j = 0; j < width.size(); ++j) {
    width[j] = table.header[j].size();
    for (const auto& row : table.rows) width[j] = std::max(width[j], row[j].size());
  }
  std::ostringstream out;
  const auto line = [&](const std::vector<std::string>& cells) {
    std::string text;
    for (std::size_t j = 0; j < cells.size(); ++j) {
      std::string cell = cells[j];
      if (j + 1 < cells.size()) cell.resize(width[j] + 2, ' ');
      text += cell;
    }
    out << text << "\n";
  };
  line(table.header);
  for (const auto& row : table.rows) line(row);
  out << "\nS = strain_rate * sqrt(<m>/k_n): strain per characteristic contact time "
         "(docs/method.md section 4.3); "
         "strain rates are per scaled second, <m>/k_n = sample.mean_mass_over_stiffness.\n";
  return out.str();
}

std::string formatPresetTableMarkdown() {
  const PresetColumns table = presetColumns();
  std::ostringstream out;
  out << "|";
  for (const auto& h : table.header) out << " " << h << " |";
  out << "\n|";
  for (std::size_t j = 0; j < table.header.size(); ++j) out << "---|";
  out << "\n";
  for (const auto& row : table.rows) {
    out << "|";
    for (const auto& cell : row) out << " " << cell << " |";
    out << "\n";
  }
  return out.str();
}

} // namespace gavel::host
