#pragma once
/// \file RunFileSchema.hpp
/// The tables of a gavel run file (docs/format.md sections 5 to 7): for /timeseries, /catalog
/// and each /traces/<k>, every column with its type, unit and description, in the order the
/// writer creates them. It is the one list of those columns: the writer (host/run/RunFile.cpp)
/// creates and fills exactly these, the reader (analysis/) and the synthetic writer
/// (analysis/synthetic/) name them from here, docs/format.md and the schema file that the
/// Python tools read (gavel_format_reference --json) are generated from it.
///
/// Adding a column: a row here (and its value in the writer's row binding,
/// host/run/RowColumns.hpp). Renaming or removing one, or changing its meaning, raises
/// kRunFormatVersion and adds a line to kRunFormatHistory.
///
/// The tables are constexpr, so a column named in code can be checked when it is compiled:
///   constexpr std::string_view kEnergyDrop = format::kCatalog.column("energy_drop").name;
/// does not compile when the catalog has no such column.
#include "core/Error.hpp"

#include <cstddef>
#include <cstdint>
#include <iterator>
#include <string>
#include <string_view>

namespace gavel::format {

/// The root attribute `format` of every run file.
inline constexpr std::string_view kRunFormat = "gavel-run";
/// The root attribute `format_version` the writer writes; readers refuse (host) or warn about
/// (analysis) a newer one.
inline constexpr std::int64_t kRunFormatVersion = 1;

/// What a version of the format changed, the oldest first (docs/format.md lists them).
struct FormatChange {
  std::int64_t version;
  std::string_view change;
};
inline constexpr FormatChange kRunFormatHistory[] = {
    {1, "the first version: the groups, columns and attributes of this document"},
};

/// How a column is stored: 1-D int64 or float64.
enum class ColumnType { Int64, Float64 };
/// "int64" or "float64".
constexpr std::string_view typeName(ColumnType type) {
  return type == ColumnType::Int64 ? "int64" : "float64";
}

/// One column of a table group.
struct Column {
  std::string_view name;
  ColumnType type;
  std::string_view unit;        ///< SI, "1" for dimensionless (the dataset's attribute `unit`)
  std::string_view description; ///< the dataset's attribute `description`
};

/// The columns of one table group.
struct Table {
  std::string_view group; ///< "timeseries", "catalog" or "traces"
  std::string_view path;  ///< where it is in the file: "/timeseries", "/catalog", "/traces/<k>"
  const Column* columns;
  std::size_t size;

  constexpr const Column* begin() const { return columns; }
  constexpr const Column* end() const { return columns + size; }
  constexpr bool has(std::string_view name) const {
    for (const Column& c : *this)
      if (c.name == name) return true;
    return false;
  }
  /// The column `name`; throws gavel::Error when the table has none (a compile error where it is
  /// evaluated as a constant).
  constexpr const Column& column(std::string_view name) const {
    for (const Column& c : *this)
      if (c.name == name) return c;
    throw Error("gavel::format: the run-file table /" + std::string(group) + " has no column '" +
                std::string(name) + "' (docs/format.md)");
  }
};

namespace detail {
inline constexpr Column kTimeseriesColumns[] = {
    {"step", ColumnType::Int64, "1", "step n since the start of the deviatoric stage"},
    {"driving", ColumnType::Int64, "1", "1 while the platens move, 0 while halted"},
    {"time", ColumnType::Float64, "s", "scaled time t since the start of the deviatoric stage"},
    {"strain_x", ColumnType::Float64, "1",
     "lateral strain (l_x0 - l_x)/l_x0, compression positive"},
    {"strain_y", ColumnType::Float64, "1", "axial strain (h_0 - h)/h_0, compression positive"},
    {"strain_v", ColumnType::Float64, "1", "volumetric strain 1 - V/V_0"},
    {"stress_x", ColumnType::Float64, "N/m", "lateral wall stress (|F_left| + |F_right|)/(2 l_y)"},
    {"stress_y", ColumnType::Float64, "N/m", "axial wall stress (|F_bottom| + |F_top|)/(2 l_x)"},
    {"porosity", ColumnType::Float64, "1", "1 - sum pi r^2 / (l_x l_y)"},
    {"elastic_energy", ColumnType::Float64, "J",
     "U: strain energy of ball-ball and ball-wall springs"},
    {"kinetic_energy", ColumnType::Float64, "J", "E_K at the half step, all disks"},
    {"kinetic_energy_gated", ColumnType::Float64, "J",
     "the E_K the gate compares with K_h and K_r (loading.gate_energy)"},
    {"kinetic_energy_onstep", ColumnType::Float64, "J",
     "on-step kinetic energy used in the energy balance"},
    {"friction_dissipation", ColumnType::Float64, "J", "D_f since the reference state"},
    {"damping_dissipation", ColumnType::Float64, "J",
     "D_d (local damping) since the reference state"},
    {"work_x", ColumnType::Float64, "J", "W_x: boundary work of the lateral walls"},
    {"work_y", ColumnType::Float64, "J", "W_y: boundary work of the platens"},
    {"energy_residual", ColumnType::Float64, "J",
     "(W_x + W_y) - (U - U_0 + D_f + D_d + E_K - E_K0)"},
    {"kinetic_reference", ColumnType::Float64, "J", "K_D = N <m> (h strain_rate)^2 / 6"},
    {"coordination", ColumnType::Float64, "1", "Z = 2 C_bb / N (NaN where not observed)"},
    {"coordination_mechanical", ColumnType::Float64, "1",
     "Z_m = (2 C_bb - N_1)/(N - N_0 - N_1) (NaN where not observed)"},
    {"rigidity_ratio", ColumnType::Float64, "1",
     "<delta>/<d> over ball-ball contacts (NaN where not observed)"},
    {"anisotropy", ColumnType::Float64, "1",
     "signed fabric anisotropy 2 (Phi_yy - Phi_xx) (NaN where not observed)"},
};
inline constexpr Column kCatalogColumns[] = {
    {"index", ColumnType::Int64, "1", "avalanche index, in onset order"},
    {"step0", ColumnType::Int64, "1", "onset step"},
    {"step_resume", ColumnType::Int64, "1", "step at which driving resumes"},
    {"restart_artefact", ColumnType::Int64, "1",
     "1: onset within restart_window steps of a resume with Delta U <= 0 (docs/method.md section "
     "8.2)"},
    {"time0", ColumnType::Float64, "s", "onset time t0: E_K first >= K_h"},
    {"strain_y0", ColumnType::Float64, "1", "axial strain at onset (frozen during the avalanche)"},
    {"strain_x0", ColumnType::Float64, "1", "lateral strain at onset"},
    {"strain_v0", ColumnType::Float64, "1", "volumetric strain at onset"},
    {"stress_y_minus", ColumnType::Float64, "N/m", "sigma_y(t-) = sigma_y(t0)"},
    {"stress_y_plus", ColumnType::Float64, "N/m", "sigma_y(t+) = sigma_y(t0 + T_sigma)"},
    {"stress_y_resume", ColumnType::Float64, "N/m", "sigma_y when driving resumes (t_r)"},
    {"stress_x0", ColumnType::Float64, "N/m", "sigma_x at onset"},
    {"duration", ColumnType::Float64, "s",
     "T: first rebound of U (dU/dt >= 0, samples every n_s steps)"},
    {"duration_stress", ColumnType::Float64, "s", "T_sigma: first rebound of sigma_y"},
    {"energy_drop", ColumnType::Float64, "J", "Delta U = U(t0) - U(t0 + T)"},
    {"stress_drop", ColumnType::Float64, "N/m",
     "Delta sigma_y = sigma_y(t0) - sigma_y(t0 + T_sigma)"},
    {"kinetic_peak", ColumnType::Float64, "J",
     "K = max E_K over [t0, t_r] - K_D(t0), with the gated E_K"},
    {"kinetic_max", ColumnType::Float64, "J", "max of the gated E_K over [t0, t_r]"},
    {"kinetic_reference", ColumnType::Float64, "J", "K_D at onset"},
    {"friction_dissipation", ColumnType::Float64, "J", "D_f over [t0, t_r]"},
    {"damping_dissipation", ColumnType::Float64, "J", "D_d over [t0, t_r]"},
    {"dissipation", ColumnType::Float64, "J", "D = D_f + D_d over [t0, t_r]"},
    {"work_x", ColumnType::Float64, "J", "W_x over [t0, t0 + T]"},
    {"work_x_relax", ColumnType::Float64, "J", "W_x over [t0, t_r]"},
    {"work_y_relax", ColumnType::Float64, "J", "W_y over [t0, t_r] (zero: platens halted)"},
    {"energy_drop_squared", ColumnType::Float64, "J^2/s",
     "Delta(U^2) = integral of (dU/dt)^2 over [t0, t0 + T]"},
    {"relaxation_time", ColumnType::Float64, "s", "t_r - t0"},
    {"elastic_energy0", ColumnType::Float64, "J", "U(t0)"},
    {"elastic_energy_resume", ColumnType::Float64, "J", "U(t_r)"},
    {"kinetic_energy0", ColumnType::Float64, "J", "E_K(t0)"},
    {"energy_residual", ColumnType::Float64, "J",
     "change of the energy-balance residual over [t0, t_r]"},
    {"coordination0", ColumnType::Float64, "1", "Z at onset (SES)"},
    {"coordination_mechanical0", ColumnType::Float64, "1", "Z_m at onset (SES)"},
    {"rigidity_ratio0", ColumnType::Float64, "1", "<delta>/<d> at onset (SES)"},
    {"anisotropy0", ColumnType::Float64, "1", "2 (Phi_yy - Phi_xx) at onset (SES)"},
    {"coordination_resume", ColumnType::Float64, "1", "Z when driving resumes"},
    {"rigidity_ratio_resume", ColumnType::Float64, "1", "<delta>/<d> when driving resumes"},
    {"anisotropy_resume", ColumnType::Float64, "1", "2 (Phi_yy - Phi_xx) when driving resumes"},
};
inline constexpr Column kTraceColumns[] = {
    {"step", ColumnType::Int64, "1", "step"},
    {"driving", ColumnType::Int64, "1", "1 while the platens move"},
    {"time", ColumnType::Float64, "s", "scaled time"},
    {"kinetic_energy", ColumnType::Float64, "J", "E_K, all disks"},
    {"kinetic_energy_gated", ColumnType::Float64, "J",
     "the E_K the gate compares with K_h and K_r"},
    {"elastic_energy", ColumnType::Float64, "J", "U"},
    {"friction_dissipation", ColumnType::Float64, "J", "D_f since the reference state"},
    {"damping_dissipation", ColumnType::Float64, "J", "D_d since the reference state"},
    {"work_x", ColumnType::Float64, "J", "W_x since the reference state"},
    {"work_y", ColumnType::Float64, "J", "W_y since the reference state"},
    {"stress_y", ColumnType::Float64, "N/m", "sigma_y"},
    {"strain_y", ColumnType::Float64, "1", "eps_y"},
    {"kinetic_reference", ColumnType::Float64, "J", "K_D"},
};
} // namespace detail

inline constexpr Table kTimeseries{"timeseries", "/timeseries", detail::kTimeseriesColumns,
                                   std::size(detail::kTimeseriesColumns)};
inline constexpr Table kCatalog{"catalog", "/catalog", detail::kCatalogColumns,
                                std::size(detail::kCatalogColumns)};
inline constexpr Table kTraces{"traces", "/traces/<k>", detail::kTraceColumns,
                               std::size(detail::kTraceColumns)};
/// Every table, in the order of docs/format.md.
inline constexpr const Table* kTables[] = {&kTimeseries, &kCatalog, &kTraces};

/// The table of `group` ("timeseries", "catalog" or "traces"); throws gavel::Error naming the
/// group and the expected names for another one.
const Table& table(std::string_view group);

/// The schema as JSON, for tools outside C++ (tests/regression/check_run_file.py reads it from
/// build/generated/run_file_schema.json): {"format", "format_version", "history": [{"version",
/// "change"}], "tables": {group: {"path", "columns": [{"name", "type", "unit",
/// "description"}]}}}.
std::string schemaJson();

} // namespace gavel::format
