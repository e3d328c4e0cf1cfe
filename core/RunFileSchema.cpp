#include "core/RunFileSchema.hpp"

#include "core/QuotedString.hpp"

namespace gavel::format {

namespace {
/// Whether every column name of `table` is there once (Table::column finds the first).
constexpr bool namesUnique(const Table& table) {
  for (std::size_t a = 0; a < table.size; ++a)
    for (std::size_t b = a + 1; b < table.size; ++b)
      if (table.columns[a].name == table.columns[b].name) return false;
  return true;
}
static_assert(namesUnique(kTimeseries) && namesUnique(kCatalog) && namesUnique(kTraces),
              "a run-file table names a column twice");

/// A JSON string literal of `text` (core/QuotedString.hpp).
std::string quoted(std::string_view text) {
  return quotedString(std::string(text));
}
} // namespace

const Table& table(std::string_view group) {
  for (const Table* t : kTables)
    if (t->group == group) return *t;
  throw Error("gavel::format: no run-file table '" + std::string(group) +
              "' (expected timeseries, catalog or traces)");
}

std::string schemaJson() {
  std::string out = "{\n  \"format\": " + quoted(kRunFormat) +
                    ",\n  \"format_version\": " + std::to_string(kRunFormatVersion) +
                    ",\n  \"history\": [";
  bool first = true;
  for (const FormatChange& h : kRunFormatHistory) {
    out += std::string(first ? "" : ",") + "\n    {\"version\": " + std::to_string(h.version) +
           ", \"change\": " + quoted(h.change) + "}";
    first = false;
  }
  out += "\n  ],\n  \"tables\": {";
  first = true;
  for (const Table* t : kTables) {
    out += std::string(first ? "" : ",") + "\n    " + quoted(t->group) +
           ": {\n      \"path\": " + quoted(t->path) + ",\n      \"columns\": [";
    bool first_column = true;
    for (const Column& c : *t) {
      out += std::string(first_column ? "" : ",") + "\n        {\"name\": " + quoted(c.name) +
             ", \"type\": " + quoted(typeName(c.type)) + ", \"unit\": " + quoted(c.unit) +
             ", \"description\": " + quoted(c.description) + "}";
      first_column = false;
    }
    out += "\n      ]\n    }";
    first = false;
  }
  return out + "\n  }\n}\n";
}

} // namespace gavel::format
