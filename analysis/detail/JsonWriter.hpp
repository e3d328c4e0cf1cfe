#pragma once
/// \file JsonWriter.hpp
/// A minimal streaming JSON writer (RFC 8259): objects, arrays, strings (quoted by
/// core/QuotedString.hpp), numbers
/// with 17 significant digits (round-trip), non-finite numbers as null. Pretty-printed with
/// two-space indentation; numeric arrays stay on one line.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace gavel::analysis::detail {

class JsonWriter {
public:
  explicit JsonWriter(std::ostream& out)
      : _out(out) {}

  JsonWriter& beginObject();
  JsonWriter& endObject();
  JsonWriter& beginArray();
  JsonWriter& endArray();
  /// The key of the next value inside an object.
  JsonWriter& key(const std::string& name);

  JsonWriter& value(double number);
  JsonWriter& value(std::int64_t number);
  JsonWriter& value(std::size_t number) { return value(static_cast<std::int64_t>(number)); }
  JsonWriter& value(int number) { return value(static_cast<std::int64_t>(number)); }
  JsonWriter& value(bool flag);
  JsonWriter& value(const std::string& text);
  JsonWriter& value(const char* text) { return value(std::string(text)); }
  JsonWriter& null();
  JsonWriter& value(const std::optional<double>& number) {
    return number ? value(*number) : null();
  }
  /// A numeric array on one line.
  JsonWriter& value(const std::vector<double>& numbers);
  JsonWriter& value(const std::vector<std::size_t>& numbers);

  /// key(name).value(v) in one call.
  template <class T>
  JsonWriter& field(const std::string& name, const T& v) {
    key(name);
    return value(v);
  }

  static std::string number(double value);

private:
  void beforeValue();
  void newline();

  std::ostream& _out;
  std::vector<bool> _first; ///< per open container: no element written yet
  std::vector<char> _kind;  ///< '{' or '['
  bool _after_key = false;
};

} // namespace gavel::analysis::detail
