// Tests of the run-file schema (core/RunFileSchema.hpp): lookups, their errors, and the JSON that
// tests/regression/check_run_file.py reads.
#include "core/RunFileSchema.hpp"
#include "core/Error.hpp"

#include <catch2/catch.hpp>

#include <cstddef>
#include <string>

namespace format = gavel::format;

namespace {
std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t count = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++count;
  return count;
}
} // namespace

TEST_CASE("schema: tables by name, columns with type and unit, errors name what is missing",
          "[schema]") {
  CHECK(&format::table("timeseries") == &format::kTimeseries);
  CHECK(&format::table("catalog") == &format::kCatalog);
  CHECK(&format::table("traces") == &format::kTraces);
  CHECK_THROWS_WITH(format::table("snapshots"),
                    "gavel::format: no run-file table 'snapshots' (expected timeseries, catalog or "
                    "traces)");

  // docs/format.md section 6: Delta U in J, float64; the avalanche index int64, dimensionless
  const format::Column& energy = format::kCatalog.column("energy_drop");
  CHECK(energy.type == format::ColumnType::Float64);
  CHECK(energy.unit == "J");
  CHECK(format::kCatalog.column("index").type == format::ColumnType::Int64);
  CHECK(format::kCatalog.column("index").unit == "1");
  CHECK(format::kTimeseries.column("stress_y").unit == "N/m");
  CHECK(format::kCatalog.column("energy_drop_squared").unit == "J^2/s");
  CHECK(format::typeName(format::ColumnType::Int64) == "int64");
  CHECK(format::typeName(format::ColumnType::Float64) == "float64");
  CHECK_FALSE(format::kTraces.has("energy_drop"));
  CHECK_THROWS_WITH(format::kTraces.column("energy_drop"),
                    "gavel::format: the run-file table /traces has no column 'energy_drop' "
                    "(docs/format.md)");
  // the writer creates the integer columns first (docs/format.md lists them in that order)
  CHECK(format::kTimeseries.columns[0].name == "step");
  CHECK(format::kTimeseries.columns[1].name == "driving");
}

TEST_CASE("schema: the JSON holds every column once and the format's name and version",
          "[schema]") {
  const std::string json = format::schemaJson();
  CHECK(occurrences(json, "\"name\": ") ==
        format::kTimeseries.size + format::kCatalog.size + format::kTraces.size);
  CHECK(occurrences(json, "\"format\": \"gavel-run\"") == 1);
  CHECK(occurrences(json, "\"format_version\": 1") == 1);
  for (const format::Table* table : format::kTables) {
    CHECK(occurrences(json, "\"" + std::string(table->group) + "\": {") == 1);
    for (const format::Column& c : *table)
      CHECK(occurrences(json, "{\"name\": \"" + std::string(c.name) + "\", \"type\": \"" +
                                  std::string(format::typeName(c.type)) + "\", \"unit\": \"" +
                                  std::string(c.unit) + "\"") >= 1);
  }
}
