#pragma once
/// \file RowColumns.hpp
/// The run-file writer's columns (host/run/RunFile.cpp): the value of each column of the
/// schema's tables (core/RunFileSchema.hpp) in the row types of host/run/Rows.hpp, held to the
/// schema column for column at compile time, how the columns are chunked and compressed, and
/// how rows are appended to them and truncated.
#include "core/Hdf5.hpp"
#include "core/RunFileSchema.hpp"
#include "host/run/Rows.hpp"
#include "kernels/EnergyBook.hpp"
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace gavel::host::detail {

/// The writer's binding of the schema's columns (core/RunFileSchema.hpp) to the row types: the
/// value of each column in a row. Names, types, units and descriptions are the schema's; the
/// static_asserts below hold each binding to its table, column for column.
template <class Row>
struct DoubleColumn {
  std::string_view name;
  double (*get)(const Row&);
};
template <class Row>
struct IntegerColumn {
  std::string_view name;
  std::int64_t (*get)(const Row&);
};

#define GAVEL_TS(member) [](const TimeseriesRow& r) { return r.state.member; }
constexpr DoubleColumn<TimeseriesRow> kTimeseriesDoubles[] = {
    {"time", GAVEL_TS(time)},
    {"strain_x", GAVEL_TS(strain_x)},
    {"strain_y", GAVEL_TS(strain_y)},
    {"strain_v", GAVEL_TS(strain_v)},
    {"stress_x", GAVEL_TS(stress_x)},
    {"stress_y", GAVEL_TS(stress_y)},
    {"porosity", GAVEL_TS(porosity)},
    {"elastic_energy", GAVEL_TS(energy.elastic_energy)},
    {"kinetic_energy", GAVEL_TS(energy.kinetic_energy)},
    {"kinetic_energy_gated", GAVEL_TS(energy.kinetic_energy_gate)},
    {"kinetic_energy_onstep", GAVEL_TS(energy.kinetic_energy_onstep)},
    {"friction_dissipation", GAVEL_TS(dissipated[kernels::kFriction])},
    {"damping_dissipation", GAVEL_TS(dissipated[kernels::kDamping])},
    {"work_x", GAVEL_TS(work_x)},
    {"work_y", GAVEL_TS(work_y)},
    {"energy_residual", GAVEL_TS(energy_residual)},
    {"kinetic_reference", GAVEL_TS(kinetic_reference)},
    {"coordination", [](const TimeseriesRow& r) { return r.coordination; }},
    {"coordination_mechanical", [](const TimeseriesRow& r) { return r.coordination_mechanical; }},
    {"rigidity_ratio", [](const TimeseriesRow& r) { return r.rigidity_ratio; }},
    {"anisotropy", [](const TimeseriesRow& r) { return r.anisotropy; }},
};
#undef GAVEL_TS
constexpr IntegerColumn<TimeseriesRow> kTimeseriesIntegers[] = {
    {"step", [](const TimeseriesRow& r) { return r.state.step; }},
    {"driving", [](const TimeseriesRow& r) { return static_cast<std::int64_t>(r.state.driving); }},
};

#define GAVEL_CAT(member) [](const CatalogRow& r) { return r.member; }
constexpr DoubleColumn<CatalogRow> kCatalogDoubles[] = {
    {"time0", GAVEL_CAT(time0)},
    {"strain_y0", GAVEL_CAT(strain_y0)},
    {"strain_x0", GAVEL_CAT(strain_x0)},
    {"strain_v0", GAVEL_CAT(strain_v0)},
    {"stress_y_minus", GAVEL_CAT(stress_y_minus)},
    {"stress_y_plus", GAVEL_CAT(stress_y_plus)},
    {"stress_y_resume", GAVEL_CAT(stress_y_resume)},
    {"stress_x0", GAVEL_CAT(stress_x0)},
    {"duration", GAVEL_CAT(duration)},
    {"duration_stress", GAVEL_CAT(duration_stress)},
    {"energy_drop", GAVEL_CAT(energy_drop)},
    {"stress_drop", GAVEL_CAT(stress_drop)},
    {"kinetic_peak", GAVEL_CAT(kinetic_peak)},
    {"kinetic_max", GAVEL_CAT(kinetic_max)},
    {"kinetic_reference", GAVEL_CAT(kinetic_reference)},
    {"friction_dissipation", GAVEL_CAT(dissipated[kernels::kFriction])},
    {"damping_dissipation", GAVEL_CAT(dissipated[kernels::kDamping])},
    {"dissipation", GAVEL_CAT(dissipation)},
    {"work_x", GAVEL_CAT(work_x)},
    {"work_x_relax", GAVEL_CAT(work_x_relax)},
    {"work_y_relax", GAVEL_CAT(work_y_relax)},
    {"energy_drop_squared", GAVEL_CAT(energy_drop_squared)},
    {"relaxation_time", GAVEL_CAT(relaxation_time)},
    {"elastic_energy0", GAVEL_CAT(elastic_energy0)},
    {"elastic_energy_resume", GAVEL_CAT(elastic_energy_resume)},
    {"kinetic_energy0", GAVEL_CAT(kinetic_energy0)},
    {"energy_residual", GAVEL_CAT(energy_residual)},
    {"coordination0", GAVEL_CAT(coordination0)},
    {"coordination_mechanical0", GAVEL_CAT(coordination_mechanical0)},
    {"rigidity_ratio0", GAVEL_CAT(rigidity_ratio0)},
    {"anisotropy0", GAVEL_CAT(anisotropy0)},
    {"coordination_resume", GAVEL_CAT(coordination_resume)},
    {"rigidity_ratio_resume", GAVEL_CAT(rigidity_ratio_resume)},
    {"anisotropy_resume", GAVEL_CAT(anisotropy_resume)},
};
#undef GAVEL_CAT
constexpr IntegerColumn<CatalogRow> kCatalogIntegers[] = {
    {"index", [](const CatalogRow& r) { return r.index; }},
    {"step0", [](const CatalogRow& r) { return r.step0; }},
    {"step_resume", [](const CatalogRow& r) { return r.step_resume; }},
    {"restart_artefact", [](const CatalogRow& r) { return r.restart_artefact; }},
};

#define GAVEL_TR(member) [](const TraceRow& r) { return r.member; }
constexpr DoubleColumn<TraceRow> kTraceDoubles[] = {
    {"time", GAVEL_TR(time)},
    {"kinetic_energy", GAVEL_TR(kinetic_energy)},
    {"kinetic_energy_gated", GAVEL_TR(kinetic_energy_gate)},
    {"elastic_energy", GAVEL_TR(elastic_energy)},
    {"friction_dissipation", GAVEL_TR(dissipated[kernels::kFriction])},
    {"damping_dissipation", GAVEL_TR(dissipated[kernels::kDamping])},
    {"work_x", GAVEL_TR(work_x)},
    {"work_y", GAVEL_TR(work_y)},
    {"stress_y", GAVEL_TR(stress_y)},
    {"strain_y", GAVEL_TR(strain_y)},
    {"kinetic_reference", GAVEL_TR(kinetic_reference)},
};
#undef GAVEL_TR
constexpr IntegerColumn<TraceRow> kTraceIntegers[] = {
    {"step", [](const TraceRow& r) { return r.step; }},
    {"driving", [](const TraceRow& r) { return r.driving; }},
};

/// How the columns are stored (docs/runs.md, "File sizes"). Each chunk is byte-shuffled and
/// deflated: a column's unfilled rows then cost next to nothing, so a chunk may hold more rows
/// than a small run writes; a chunk that gets rows is compressed anew at every flush, so it stays
/// small. The chunks hold a ci run's time series (1834 rows), catalog (36) and each trace (500
/// to 900) in one; level 1 against 4 and 9 was measured on the ci run.
inline constexpr hsize_t kTimeseriesChunkRows = 2048; ///< 16 KiB of one column [rows]
inline constexpr hsize_t kCatalogChunkRows = 256;     ///< 2 KiB [rows]
inline constexpr hsize_t kTraceChunkRows = 1024;      ///< 8 KiB [rows]
inline constexpr int kDeflateLevel = 1;

template <class Row>
struct RowBinding {
  const format::Table* table;
  const DoubleColumn<Row>* doubles;
  std::size_t double_count;
  const IntegerColumn<Row>* integers;
  std::size_t integer_count;

  constexpr double (*real(std::string_view name) const)(const Row&) {
    for (std::size_t k = 0; k < double_count; ++k)
      if (doubles[k].name == name) return doubles[k].get;
    return nullptr;
  }
  constexpr std::int64_t (*integer(std::string_view name) const)(const Row&) {
    for (std::size_t k = 0; k < integer_count; ++k)
      if (integers[k].name == name) return integers[k].get;
    return nullptr;
  }
  /// Every column of the table bound once, with the table's type, and no other column.
  constexpr bool exact() const {
    if (table->size != double_count + integer_count) return false;
    for (const format::Column& c : *table)
      if (c.type == format::ColumnType::Float64 ? real(c.name) == nullptr
                                                : integer(c.name) == nullptr)
        return false;
    return true;
  }
};

template <class Row, std::size_t D, std::size_t I>
constexpr RowBinding<Row> bind(const format::Table& table, const DoubleColumn<Row> (&doubles)[D],
                               const IntegerColumn<Row> (&integers)[I]) {
  return {&table, doubles, D, integers, I};
}

// The tables and bindings are constexpr without inline: internal linkage (this header has one
// includer, RunFile.cpp), so that the lambdas' function pointers are constant expressions in the
// static_asserts below; an inline variable's lambda gets a weak symbol, whose address GCC does
// not treat as a constant non-null pointer under -fsanitize=undefined.
constexpr auto kTimeseriesColumns =
    bind(format::kTimeseries, kTimeseriesDoubles, kTimeseriesIntegers);
constexpr auto kCatalogColumns = bind(format::kCatalog, kCatalogDoubles, kCatalogIntegers);
constexpr auto kTraceColumns = bind(format::kTraces, kTraceDoubles, kTraceIntegers);
static_assert(kTimeseriesColumns.exact(),
              "the writer's /timeseries values must match format::kTimeseries column for column");
static_assert(kCatalogColumns.exact(),
              "the writer's /catalog values must match format::kCatalog column for column");
static_assert(kTraceColumns.exact(),
              "the writer's /traces/<k> values must match format::kTraces column for column");

/// Whether `table` has a column `<name>_dissipation` for every channel of the energy book
/// (kernels/EnergyBook.hpp), so that a new channel does not compile before its columns exist.
constexpr bool hasDissipationColumns(const format::Table& table) {
  constexpr std::string_view suffix = "_dissipation";
  for (const char* channel : kernels::kDissipationNames) {
    const std::string_view name(channel);
    bool found = false;
    for (const format::Column& c : table)
      found =
          found || (c.name.size() == name.size() + suffix.size() &&
                    c.name.substr(0, name.size()) == name && c.name.substr(name.size()) == suffix);
    if (!found) return false;
  }
  return true;
}
static_assert(hasDissipationColumns(format::kTimeseries) &&
                  hasDissipationColumns(format::kTraces) && hasDissipationColumns(format::kCatalog),
              "every dissipation channel of kernels/EnergyBook.hpp needs its column "
              "<name>_dissipation in /timeseries, /traces/<k> and /catalog, bound above");
static_assert(sizeof(kernels::EnergyLevels) == 4 * sizeof(double),
              "a new member of kernels::EnergyLevels needs its /timeseries column "
              "(core/RunFileSchema.hpp), bound above");

/// The table's columns, created empty in the table's order.
template <class Row>
void makeColumns(hdf5::Group& g, const RowBinding<Row>& binding, hsize_t chunk_rows) {
  for (const format::Column& c : *binding.table) {
    const std::string name(c.name), unit(c.unit), description(c.description);
    if (c.type == format::ColumnType::Int64)
      g.createColumn<std::int64_t>(name, unit, description, chunk_rows, kDeflateLevel);
    else
      g.createColumn<double>(name, unit, description, chunk_rows, kDeflateLevel);
  }
}

template <class Row>
void appendRows(hdf5::Group& g, const std::vector<Row>& rows, const RowBinding<Row>& binding) {
  if (rows.empty()) return;
  std::vector<std::int64_t> ints(rows.size());
  std::vector<double> values(rows.size());
  for (const format::Column& c : *binding.table) {
    const std::string name(c.name);
    if (c.type == format::ColumnType::Int64) {
      const auto get = binding.integer(c.name);
      for (std::size_t k = 0; k < rows.size(); ++k) ints[k] = get(rows[k]);
      g.openColumn<std::int64_t>(name).append(ints);
    } else {
      const auto get = binding.real(c.name);
      for (std::size_t k = 0; k < rows.size(); ++k) values[k] = get(rows[k]);
      g.openColumn<double>(name).append(values);
    }
  }
}

template <class Row>
void truncateRows(hdf5::Group& g, hsize_t n, const RowBinding<Row>& binding) {
  for (const format::Column& c : *binding.table) {
    const std::string name(c.name);
    if (!g.exists(name)) continue;
    if (c.type == format::ColumnType::Int64)
      g.openColumn<std::int64_t>(name).truncate(n);
    else
      g.openColumn<double>(name).truncate(n);
  }
  g.writeAttribute("rows", static_cast<std::int64_t>(n));
}

} // namespace gavel::host::detail
