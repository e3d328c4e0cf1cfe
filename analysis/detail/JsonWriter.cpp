#include "analysis/detail/JsonWriter.hpp"

#include "core/QuotedString.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>

namespace gavel::analysis::detail {

std::string JsonWriter::number(double value) {
  if (!std::isfinite(value)) return "null";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", value);
  // Prefer the shortest text that reads back the same.
  for (int digits = 6; digits < 17; ++digits) {
    char shorter[32];
    std::snprintf(shorter, sizeof shorter, "%.*g", digits, value);
    if (std::strtod(shorter, nullptr) == value) return shorter;
  }
  return buffer;
}

void JsonWriter::newline() {
  _out << '\n';
  for (std::size_t i = 0; i < _kind.size(); ++i) _out << "  ";
}

void JsonWriter::beforeValue() {
  if (_after_key) {
    _after_key = false;
    return;
  }
  if (_kind.empty()) return;
  if (!_first.back()) _out << ',';
  _first.back() = false;
  if (_kind.back() == '[') newline();
}

JsonWriter& JsonWriter::beginObject() {
  beforeValue();
  _out << '{';
  _kind.push_back('{');
  _first.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::endObject() {
  const bool empty = _first.back();
  _kind.pop_back();
  _first.pop_back();
  if (!empty) newline();
  _out << '}';
  if (_kind.empty()) _out << '\n';
  return *this;
}

JsonWriter& JsonWriter::beginArray() {
  beforeValue();
  _out << '[';
  _kind.push_back('[');
  _first.push_back(true);
  return *this;
}

JsonWriter& JsonWriter::endArray() {
  const bool empty = _first.back();
  _kind.pop_back();
  _first.pop_back();
  if (!empty) newline();
  _out << ']';
  return *this;
}

JsonWriter& JsonWriter::key(const std::string& name) {
  if (!_first.back()) _out << ',';
  _first.back() = false;
  newline();
  _out << quotedString(name) << ": ";
  _after_key = true;
  return *this;
}

JsonWriter& JsonWriter::value(double number_value) {
  beforeValue();
  _out << number(number_value);
  return *this;
}

JsonWriter& JsonWriter::value(std::int64_t number_value) {
  beforeValue();
  _out << number_value;
  return *this;
}

JsonWriter& JsonWriter::value(bool flag) {
  beforeValue();
  _out << (flag ? "true" : "false");
  return *this;
}

JsonWriter& JsonWriter::value(const std::string& text) {
  beforeValue();
  _out << quotedString(text);
  return *this;
}

JsonWriter& JsonWriter::null() {
  beforeValue();
  _out << "null";
  return *this;
}

JsonWriter& JsonWriter::value(const std::vector<double>& numbers) {
  beforeValue();
  _out << '[';
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    if (i > 0) _out << ", ";
    _out << number(numbers[i]);
  }
  _out << ']';
  return *this;
}

JsonWriter& JsonWriter::value(const std::vector<std::size_t>& numbers) {
  beforeValue();
  _out << '[';
  for (std::size_t i = 0; i < numbers.size(); ++i) {
    if (i > 0) _out << ", ";
    _out << numbers[i];
  }
  _out << ']';
  return *this;
}

} // namespace gavel::analysis::detail
