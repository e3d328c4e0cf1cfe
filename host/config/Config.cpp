/// \file Config.cpp
/// Parsing (TOML files, --set), validation, the resolved TOML text and derived quantities.
#include "host/config/Config.hpp"
#include "core/Error.hpp"
#include "host/config/ConfigDetail.hpp"
#include "host/config/ConfigKeys.hpp"
#include "kernels/LoadingReference.hpp"
#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string_view>
#include <toml.hpp>

namespace gavel::host {

namespace {

using detail::KeyEntry;
using detail::Value;

constexpr double pi = 3.14159265358979323846;
/// 2D random sequential addition saturates near 0.547 area fraction (docs/method.md section 5.2).
constexpr double max_placement_fraction = 0.5;
/// The smallest box side, in r_max (the cross-check of a box too small for its disks).
constexpr double min_box_side_in_r_max = 4.0;

[[noreturn]] void fail(const std::string& message) {
  throw Error("gavel::Config: " + message);
}

std::string trim(const std::string& text) {
  const auto first = text.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  const auto last = text.find_last_not_of(" \t\r\n");
  return text.substr(first, last - first + 1);
}

/// A TOML value as the user wrote it, for "got ..." in messages.
std::string describe(const toml::value& v) {
  switch (v.type()) {
  case toml::value_t::boolean:
    return v.as_boolean() ? "true" : "false";
  case toml::value_t::integer:
    return std::to_string(v.as_integer());
  case toml::value_t::floating:
    return formatReal(v.as_floating(), true);
  case toml::value_t::string:
    return detail::clipped(quotedString(v.as_string().str));
  case toml::value_t::array: {
    // stops once the text is past what a message shows
    std::string text = "[";
    const auto& array = v.as_array();
    for (std::size_t i = 0; i < array.size(); ++i) {
      text += (i ? ", " : "") + describe(array[i]);
      if (text.size() > 200) {
        return detail::clipped(text) + ", an array of " + std::to_string(array.size()) +
               " elements";
      }
    }
    return text + "]";
  }
  case toml::value_t::table:
    return "a table";
  case toml::value_t::empty:
    return "nothing";
  default:
    return "a date/time";
  }
}

/// Whether the source text of an integer value (decimal, 0x, 0o or 0b, with '_' separators)
/// is exactly `value`.
bool literalIs(const toml::value& v, std::int64_t value) {
  const auto where = v.location();
  const std::string& line = where.line_str();
  if (where.column() < 1 || where.column() - 1 + where.region() > line.size()) return false;
  std::string token;
  for (char c : line.substr(where.column() - 1, where.region()))
    if (c != '_') token += c;
  bool negative = false;
  if (!token.empty() && (token[0] == '+' || token[0] == '-')) {
    negative = token[0] == '-';
    token.erase(0, 1);
  }
  int base = 10;
  if (token.size() > 2 && token[0] == '0' &&
      (token[1] == 'x' || token[1] == 'o' || token[1] == 'b')) {
    base = token[1] == 'x' ? 16 : token[1] == 'o' ? 8 : 2;
    token.erase(0, 2);
  }
  if (token.empty() || token.size() > 70) return false;
  errno = 0;
  char* end = nullptr;
  const unsigned long long magnitude = std::strtoull(token.c_str(), &end, base);
  if (errno == ERANGE || end != token.c_str() + token.size()) return false;
  const unsigned long long expected = value < 0 ? 0ULL - static_cast<unsigned long long>(value)
                                                : static_cast<unsigned long long>(value);
  return magnitude == expected && negative == (value < 0);
}

/// A TOML number as a double, when it is one exactly.
std::optional<double> asReal(const toml::value& v) {
  if (v.is_floating()) return v.as_floating();
  if (v.is_integer()) {
    const std::int64_t i = v.as_integer();
    constexpr std::int64_t exact = std::int64_t(1) << 53;
    if (i >= -exact && i <= exact) return static_cast<double>(i);
  }
  return std::nullopt;
}

/// The value in the key's kind, or nothing when its TOML type does not fit.
std::optional<Value> convert(const KeyInfo& info, const toml::value& v) {
  switch (info.kind) {
  case KeyKind::Real:
    if (auto x = asReal(v)) return Value(*x);
    return std::nullopt;
  case KeyKind::RealOrCalibrate:
    if (auto x = asReal(v)) return Value(*x);
    if (v.is_string() && v.as_string().str == "calibrate") return Value(std::string("calibrate"));
    return std::nullopt;
  case KeyKind::Integer:
    if (v.is_integer()) return Value(static_cast<std::int64_t>(v.as_integer()));
    return std::nullopt;
  case KeyKind::Boolean:
    if (v.is_boolean()) return Value(v.as_boolean());
    return std::nullopt;
  case KeyKind::String:
    if (v.is_string()) return Value(v.as_string().str);
    return std::nullopt;
  case KeyKind::IntegerList: {
    if (!v.is_array()) return std::nullopt;
    std::vector<std::int64_t> list;
    for (const auto& element : v.as_array()) {
      if (!element.is_integer()) return std::nullopt;
      list.push_back(element.as_integer());
    }
    return Value(std::move(list));
  }
  case KeyKind::RealList: {
    if (!v.is_array()) return std::nullopt;
    std::vector<double> list;
    for (const auto& element : v.as_array()) {
      const auto x = asReal(element);
      if (!x) return std::nullopt;
      list.push_back(*x);
    }
    return Value(std::move(list));
  }
  }
  return std::nullopt;
}

/// Checks type and range of one value and stores it; `where` ends the message
/// (" (in file run.toml, line 3)", " (in --set a.b=c)").
void assign(Config& config, const KeyEntry& entry, const toml::value& v, const std::string& where) {
  // toml11 saturates integers that overflow 64 bits instead of failing; a literal that is the
  // limit itself (run.seed = 9223372036854775807) is kept
  const auto saturated = [](const toml::value& x) {
    return x.is_integer() &&
           (x.as_integer() == std::numeric_limits<std::int64_t>::max() ||
            x.as_integer() == std::numeric_limits<std::int64_t>::min()) &&
           !literalIs(x, x.as_integer());
  };
  bool overflow = saturated(v);
  if (v.is_array())
    for (const auto& element : v.as_array()) overflow = overflow || saturated(element);
  if (overflow)
    fail("key '" + entry.info.key + "' must be " + entry.info.expectation() +
         ", got an integer outside the 64-bit range" + where);
  const auto value = convert(entry.info, v);
  if (!value)
    fail("key '" + entry.info.key + "' must be " + entry.info.expectation() + ", got " +
         describe(v) + where);
  if (const auto problem = detail::rangeProblem(entry.info, *value))
    fail("key '" + entry.info.key + "' " + *problem + where);
  entry.put(config, *value);
}

std::string presetList() {
  std::string text;
  for (const auto& name : presetNames()) text += (text.empty() ? "" : ", ") + name;
  return text;
}

/// " (did you mean 'D5kSc5'?)" for a preset name that differs only in case, else "".
std::string presetSuggestion(const std::string& name) {
  const auto lower = [](std::string s) {
    for (auto& ch : s)
      if (ch >= 'A' && ch <= 'Z') ch = static_cast<char>(ch - 'A' + 'a');
    return s;
  };
  for (const auto& candidate : presetNames())
    if (lower(candidate) == lower(name)) return " (did you mean '" + candidate + "'?)";
  return "";
}

std::string lineOf(const toml::value& v) {
  const auto line = v.location().line();
  return line > 0 ? ", line " + std::to_string(line) : "";
}

struct UnknownKey {
  std::uint_least32_t line;
  std::string key;
};

/// Every key of the file that the schema does not know, in line order.
std::vector<UnknownKey> unknownKeys(const toml::value& root, const std::string& origin) {
  std::vector<UnknownKey> unknown;
  const auto sections = configSections();
  for (const auto& [name, value] : root.as_table()) {
    const bool known_section = std::find(sections.begin(), sections.end(), name) != sections.end();
    if (known_section && !value.is_table())
      fail("'" + name + "' must be a table ([" + name + "]), got " + describe(value) +
           " (in file " + origin + lineOf(value) + ")");
    if (!value.is_table()) {
      unknown.push_back({value.location().line(), name});
      continue;
    }
    if (value.as_table().empty() && !known_section) {
      unknown.push_back({value.location().line(), name});
      continue;
    }
    for (const auto& [key, inner] : value.as_table()) {
      const std::string full = name + "." + key;
      if (!detail::findEntry(full)) unknown.push_back({inner.location().line(), full});
    }
  }
  std::sort(unknown.begin(), unknown.end(), [](const UnknownKey& a, const UnknownKey& b) {
    return a.line != b.line ? a.line < b.line : a.key < b.key;
  });
  return unknown;
}

std::string suggestion(const std::string& key) {
  const std::string suggested = detail::suggestKey(key);
  return suggested.empty() ? "" : " (did you mean '" + suggested + "'?)";
}

/// toml11's message without its "[error] " prefix: "what, line N:\n<source excerpt>".
std::string tomlMessage(const std::string& what) {
  std::string text = what;
  if (text.rfind("[error] ", 0) == 0) text.erase(0, 8);
  // its source excerpt is the whole line: each line of the message is cut to a readable length
  std::string message;
  std::size_t begin = 0;
  while (begin <= text.size()) {
    auto end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    message += (begin ? "\n" : "") + detail::clipped(text.substr(begin, end - begin));
    begin = end + 1;
  }
  return message;
}

/// A one-line array of numbers taken out of the text before toml11 parses it (see parseToml).
struct LongArray {
  std::vector<std::string> path; ///< section parts, then the key's parts
  std::string elements;          ///< the text between the brackets
};

/// The number a TOML integer or float literal denotes (with '_' separators, 0x/0o/0b, inf,
/// nan), or nothing when the token is not one.
std::optional<toml::value> numberToken(std::string token) {
  token.erase(std::remove(token.begin(), token.end(), '_'), token.end());
  if (token.empty()) return std::nullopt;
  const bool is_float = token.find_first_of(".eEn") != std::string::npos &&
                        token.find_first_of("xob") == std::string::npos;
  errno = 0;
  char* end = nullptr;
  if (is_float) {
    const double x = std::strtod(token.c_str(), &end);
    if (end != token.c_str() + token.size()) return std::nullopt;
    return toml::value(x);
  }
  std::size_t at = 0;
  const bool negative = token[0] == '-';
  if (token[0] == '+' || token[0] == '-') at = 1;
  int base = 10;
  if (token.size() > at + 2 && token[at] == '0' &&
      (token[at + 1] == 'x' || token[at + 1] == 'o' || token[at + 1] == 'b')) {
    if (at == 1) return std::nullopt; // TOML: no sign on 0x/0o/0b
    base = token[at + 1] == 'x' ? 16 : token[at + 1] == 'o' ? 8 : 2;
    at += 2;
  }
  const std::string digits = token.substr(at);
  if (digits.empty() || digits[0] == '+' || digits[0] == '-') return std::nullopt;
  const unsigned long long magnitude = std::strtoull(digits.c_str(), &end, base);
  if (end != digits.c_str() + digits.size()) return std::nullopt;
  // like toml11: beyond 64 bits saturates (and is then reported as outside the range)
  const unsigned long long limit = negative ? 9223372036854775808ULL : 9223372036854775807ULL;
  if (errno == ERANGE || magnitude > limit)
    return toml::value(negative ? std::numeric_limits<std::int64_t>::min()
                                : std::numeric_limits<std::int64_t>::max());
  return toml::value(negative ? static_cast<std::int64_t>(0ULL - magnitude)
                              : static_cast<std::int64_t>(magnitude));
}

/// toml11 3.7 looks for comments around every value over the whole line the value is on, so a
/// one-line array of n elements costs O(n^2) (80k trace indices: 38 s). Each long line
/// `key = [numbers]` (the list keys hold numbers) loses its elements here, and
/// restoreLongArrays puts them back after parsing; line numbers stay as they were.
std::vector<LongArray> extractLongArrays(std::string& text) {
  constexpr std::size_t long_line = 4096;
  std::vector<LongArray> found;
  std::vector<std::string> section;
  bool section_ok = true;
  bool in_multiline = false;
  const auto is_key_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.';
  };
  const auto split = [](const std::string& dotted) {
    std::vector<std::string> parts;
    std::size_t begin = 0;
    for (;;) {
      const auto dot = dotted.find('.', begin);
      parts.push_back(dotted.substr(begin, dot == std::string::npos ? dot : dot - begin));
      if (dot == std::string::npos) return parts;
      begin = dot + 1;
    }
  };
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::string_view line(text.data() + begin, end - begin);
    // multi-line strings: toggled by each """ or ''' (a line with one is left alone)
    std::size_t quotes = 0;
    for (const char* fence : {"\"\"\"", "'''"})
      for (auto at = line.find(fence); at != std::string_view::npos; at = line.find(fence, at + 3))
        ++quotes;
    const bool was_in_multiline = in_multiline;
    if (quotes % 2 == 1) in_multiline = !in_multiline;
    const auto first = line.find_first_not_of(" \t");
    if (was_in_multiline || quotes > 0 || first == std::string_view::npos) {
      begin = end + 1;
      continue;
    }
    if (line[first] == '[') { // a table header
      const auto close = line.find(']', first);
      const std::string name(
          line.substr(first + 1, close == std::string_view::npos ? 0 : close - first - 1));
      section_ok = close != std::string_view::npos && !name.empty() &&
                   std::all_of(name.begin(), name.end(), is_key_char);
      section = section_ok ? split(name) : std::vector<std::string>();
    } else if (line.size() > long_line && section_ok) {
      std::size_t at = first;
      while (at < line.size() && is_key_char(line[at])) ++at;
      const std::string key(line.substr(first, at - first));
      while (at < line.size() && (line[at] == ' ' || line[at] == '\t')) ++at;
      bool ok = !key.empty() && at < line.size() && line[at] == '=';
      if (ok) {
        ++at;
        while (at < line.size() && (line[at] == ' ' || line[at] == '\t')) ++at;
        ok = at < line.size() && line[at] == '[';
      }
      const std::size_t open = at;
      const std::size_t close = ok ? line.find(']', open) : std::string_view::npos;
      ok = ok && close != std::string_view::npos;
      if (ok) {
        const auto rest = line.substr(close + 1);
        const auto after = rest.find_first_not_of(" \t\r");
        const auto inside = line.substr(open + 1, close - open - 1);
        ok = (after == std::string_view::npos || rest[after] == '#') &&
             inside.find_first_not_of("0123456789abcdefABCDEFxoinf+-._, \t") ==
                 std::string_view::npos;
      }
      if (ok) {
        LongArray array;
        array.path = section;
        for (auto& part : split(key)) array.path.push_back(part);
        array.elements = std::string(line.substr(open + 1, close - open - 1));
        const std::size_t removed = close - open - 1;
        text.erase(begin + open + 1, removed);
        end -= removed;
        found.push_back(std::move(array));
      }
    }
    begin = end + 1;
  }
  return found;
}

/// Puts the elements extractLongArrays took out back into the parsed tree; false when an
/// element is no number (the original text is then parsed by toml11 for its message).
bool restoreLongArrays(toml::value& root, const std::vector<LongArray>& arrays) {
  for (const auto& array : arrays) {
    toml::value* v = &root;
    for (const auto& part : array.path) {
      if (!v->is_table() || !v->as_table().count(part)) return false;
      v = &v->as_table().at(part);
    }
    if (!v->is_array() || !v->as_array().empty()) return false;
    toml::array elements;
    const std::string& text = array.elements;
    std::size_t begin = 0;
    bool last_empty = false;
    while (begin <= text.size()) {
      auto comma = text.find(',', begin);
      if (comma == std::string::npos) comma = text.size();
      const auto token = trim(text.substr(begin, comma - begin));
      if (token.empty()) {
        if (comma != text.size() || last_empty) return false; // "1,,2", "[,1]"
        last_empty = true;
      } else if (const auto number = numberToken(token)) {
        elements.push_back(*number);
      } else {
        return false;
      }
      if (comma == text.size()) break;
      last_empty = token.empty();
      begin = comma + 1;
    }
    v->as_array() = std::move(elements); // keeps the location of "[]" for messages
  }
  return true;
}

toml::value parseToml(const std::string& original, const std::string& origin) {
  std::string text = original;
  const auto arrays = extractLongArrays(text);
  if (!arrays.empty()) {
    try {
      std::istringstream stream(text);
      toml::value root = toml::parse(stream, origin);
      if (restoreLongArrays(root, arrays)) return root;
    } catch (const std::exception&) {
      // the original text gives the message
    }
    text = original;
  }
  std::istringstream stream(text);
  try {
    return toml::parse(stream, origin);
  } catch (const toml::exception& e) {
    fail("malformed TOML in file " + origin + " at line " + std::to_string(e.location().line()) +
         ": " + tomlMessage(e.what()));
  } catch (const std::exception& e) {
    fail("malformed TOML in file " + origin + ": " + tomlMessage(e.what()));
  }
}

/// The value text of a --set as a TOML value of the key's kind, where it reads as one; else a
/// TOML string of the raw text (which then fails the type check with "got \"text\"").
toml::value setValue(const KeyInfo& info, const std::string& text) {
  const auto quoted = text.size() >= 2 && ((text.front() == '"' && text.back() == '"') ||
                                           (text.front() == '\'' && text.back() == '\''));
  if (info.kind == KeyKind::String && !quoted) return toml::value(text);
  if (info.kind == KeyKind::RealOrCalibrate && text == "calibrate") return toml::value(text);
  std::string literal = text;
  if ((info.kind == KeyKind::IntegerList || info.kind == KeyKind::RealList) &&
      (literal.empty() || literal.front() != '['))
    literal = "[" + literal + "]";
  if (literal.find('\n') == std::string::npos && !literal.empty()) {
    try {
      std::istringstream stream("value = " + literal + "\n");
      const toml::value parsed = toml::parse(stream, "--set");
      const auto& table = parsed.as_table();
      if (table.size() == 1 && table.count("value")) return table.at("value");
    } catch (const std::exception&) {
      // not a TOML value: fall through
    }
  }
  // Numbers TOML does not accept but a command line may carry: ".5", "1.", "+.5e3".
  if (info.kind == KeyKind::Real || info.kind == KeyKind::RealOrCalibrate) {
    char* end = nullptr;
    const double x = std::strtod(text.c_str(), &end);
    if (!text.empty() && end == text.c_str() + text.size() && std::isfinite(x) &&
        text.find_first_of("xXpP") == std::string::npos)
      return toml::value(x);
  }
  return toml::value(text);
}

std::string real(double x) {
  return formatReal(x);
}

/// A derived number for messages and comments: 4 significant digits.
std::string approx(double x) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", x);
  return buffer;
}

} // namespace

// ---------------------------------------------------------------------------------------------

Config Config::defaults() {
  return Config();
}

Config Config::fromToml(const std::string& text, const std::string& origin) {
  const toml::value root = parseToml(text, origin);
  const auto unknown = unknownKeys(root, origin);
  if (!unknown.empty()) {
    std::string message = "unknown key '" + detail::clipped(unknown[0].key) + "' in file " +
                          origin +
                          (unknown[0].line > 0 ? ", line " + std::to_string(unknown[0].line) : "") +
                          suggestion(unknown[0].key);
    if (unknown.size() > 1) {
      message += "; also unknown:";
      for (std::size_t i = 1; i < unknown.size(); ++i)
        message += (i > 1 ? "," : "") + std::string(" '") + detail::clipped(unknown[i].key) + "'" +
                   suggestion(unknown[i].key);
    }
    fail(message);
  }
  const auto& sections = root.as_table();
  const auto lookup = [&](const std::string& key) -> const toml::value* {
    const auto dot = key.find('.');
    const auto section = sections.find(key.substr(0, dot));
    if (section == sections.end()) return nullptr;
    const auto& table = section->second.as_table();
    const auto it = table.find(key.substr(dot + 1));
    return it == table.end() ? nullptr : &it->second;
  };

  // The base: defaults, or the preset the file names.
  Config config = defaults();
  if (const toml::value* name = lookup("run.preset")) {
    if (!name->is_string())
      fail("key 'run.preset' must be a preset name (a string), got " + describe(*name) +
           " (in file " + origin + lineOf(*name) + ")");
    const std::string& preset_name = name->as_string().str;
    if (!preset_name.empty()) {
      if (!isPreset(preset_name))
        fail("key 'run.preset' must name a preset, got " +
             detail::clipped(quotedString(preset_name)) + " (in file " + origin + lineOf(*name) +
             ")" + presetSuggestion(preset_name) + " (presets: " + presetList() + ")");
      config = preset(preset_name);
    }
  }
  for (const auto& entry : detail::keyEntries())
    if (const toml::value* v = lookup(entry.info.key))
      assign(config, entry, *v, " (in file " + origin + lineOf(*v) + ")");
  return config;
}

Config Config::load(const std::string& preset_or_path) {
  if (isPreset(preset_or_path)) return preset(preset_or_path);
  std::error_code error;
  const bool is_file = std::filesystem::is_regular_file(preset_or_path, error);
  std::ifstream in;
  if (is_file) in.open(preset_or_path, std::ios::binary);
  std::ostringstream text;
  if (in) text << in.rdbuf();
  if (!is_file || !in || in.bad())
    fail("'" + detail::clipped(preset_or_path) + "' is neither a preset nor a readable file" +
         presetSuggestion(preset_or_path) + " (presets: " + presetList() + ")");
  return fromToml(text.str(), preset_or_path);
}

void Config::set(const std::string& assignment) {
  const auto equals = assignment.find('=');
  if (equals == std::string::npos)
    fail("--set expects key=value, got " + detail::clipped(quotedString(assignment)));
  const std::string key = trim(assignment.substr(0, equals));
  const std::string text = trim(assignment.substr(equals + 1));
  const std::string where = " (in --set " + detail::clipped(assignment) + ")";
  const KeyEntry* entry = detail::findEntry(key);
  if (!entry)
    fail("unknown key '" + detail::clipped(key) + "' in --set " + detail::clipped(assignment) +
         suggestion(key));
  if (key == "run.preset")
    fail("key 'run.preset' cannot be set with --set: it records the preset the configuration "
         "started from; name the preset as the run's input instead (in --set " +
         detail::clipped(assignment) + ")");
  assign(*this, *entry, setValue(entry->info, text), where);
}

void Config::validate() const {
  // Keys without default.
  for (const auto& entry : detail::keyEntries()) {
    if (!entry.info.required) continue;
    const Value v = entry.get(*this);
    const bool missing =
        (std::holds_alternative<std::int64_t>(v) && std::get<std::int64_t>(v) == 0) ||
        (std::holds_alternative<double>(v) && std::isnan(std::get<double>(v)));
    if (missing)
      fail("key '" + entry.info.key + "' has no default and is not set (give it in the file, " +
           "with --set " + entry.info.key +
           "=..., or start from a preset; presets: " + presetList() + ")");
  }
  // Each key on its own.
  for (const auto& entry : detail::keyEntries())
    if (const auto problem = detail::rangeProblem(entry.info, entry.get(*this)))
      fail("key '" + entry.info.key + "' " + *problem);

  // Cross-checks.
  if (sample.radius_max < sample.radius_min)
    fail("key 'sample.radius_max' must be >= sample.radius_min = " + real(sample.radius_min) +
         ", got " + formatReal(sample.radius_max, true));
  if (sample.mean_radius < sample.radius_min || sample.mean_radius > sample.radius_max)
    fail("key 'sample.mean_radius' must be in [sample.radius_min, sample.radius_max] = [" +
         real(sample.radius_min) + ", " + real(sample.radius_max) + "], got " +
         formatReal(sample.mean_radius, true));
  if (!(loading.resume_factor < loading.halt_factor))
    fail("key 'loading.resume_factor' must be < loading.halt_factor = " +
         real(loading.halt_factor) + ", got " + formatReal(loading.resume_factor, true));
  for (const double strain : output.snapshot_strains)
    if (strain > loading.until_strain)
      fail("key 'output.snapshot_strains' must hold strains in [0, loading.until_strain] = [0, " +
           real(loading.until_strain) + "], got " +
           detail::clipped(detail::formatValue(Value(output.snapshot_strains))));

  // A box too small for its disks.
  const double width = boxWidth();
  const double height = boxHeight();
  const double min_side = min_box_side_in_r_max * sample.radius_max;
  if (!(width >= min_side) || !(height >= min_side))
    fail("box too small for its disks: width " + approx(width) + " m x height " + approx(height) +
         " m (A = N pi <r^2> / (1 - phi_0), w = sqrt(A / aspect), h = aspect w, from "
         "sample.particles = " +
         std::to_string(sample.particles) + ", sample.porosity = " + real(sample.porosity) +
         ", sample.aspect_ratio = " + real(sample.aspect_ratio) + ", radii [" +
         real(sample.radius_min) + ", " + real(sample.radius_max) +
         "] m); both sides must be >= 4 sample.radius_max = " + approx(min_side) + " m");

  // Random sequential placement of disks r_i / lambda_0 in the box (docs/method.md section 5.2).
  const double fraction = placementSolidFraction();
  if (!(fraction <= max_placement_fraction))
    fail("initial placement impossible: solid fraction (1 - sample.porosity) / "
         "preparation.initial_scale^2 = (1 - " +
         real(sample.porosity) + ") / " + real(preparation.initial_scale) +
         "^2 = " + approx(fraction) + " must be <= " + real(max_placement_fraction) +
         " (random sequential addition saturates near 0.547); raise preparation.initial_scale "
         "or sample.porosity");
}

std::string Config::toToml() const {
  std::ostringstream out;
  out << "# gavel configuration: the full resolved configuration, every key (SI units; 2D disks\n"
         "# of unit thickness: stresses in N/m, energies in J per metre). Keys and meanings:\n"
         "# docs/configuration.md.\n";
  out << "# derived: box " << approx(boxWidth()) << " m x " << approx(boxHeight())
      << " m, <r^2> = " << approx(meanSquareRadius()) << " m^2, <m> = " << approx(meanMass())
      << " kg, rho_s = " << approx(solidDensity()) << " kg/m^2,\n"
      << "#   S = strain_rate sqrt(<m>/k_n) = " << approx(scaledStrainRate())
      << ", K_D at start = " << approx(referenceKineticEnergy())
      << " J, placement solid fraction = " << approx(placementSolidFraction()) << "\n";
  std::string section;
  for (const auto& entry : detail::keyEntries()) {
    if (entry.info.section() != section) {
      section = entry.info.section();
      out << "\n[" << section << "]\n";
    }
    std::string line = entry.info.name() + " = " + detail::formatValue(entry.get(*this));
    if (line.size() < 38) line.resize(38, ' ');
    out << line << "  # [" << entry.info.unit << "]";
    if (entry.info.key == "preparation.confining_stress" &&
        detail::sameValue(entry.get(*this), Value(loading.confining_stress)))
      out << " (= loading.confining_stress)";
    out << "\n";
  }
  return out.str();
}

// --- derived quantities ---

std::vector<double> Config::snapshotStrains() const {
  if (!output.snapshot_strains.empty()) return output.snapshot_strains;
  std::vector<double> strains;
  const std::int64_t n = output.snapshot_intervals;
  for (std::int64_t k = 0; k <= n && n > 0; ++k)
    // the last one is until_strain itself (u n / n may round away from u)
    strains.push_back(k == n
                          ? loading.until_strain
                          : loading.until_strain * static_cast<double>(k) / static_cast<double>(n));
  return strains;
}

double Config::preparationConfiningStress() const {
  return preparation.confining_stress.value_or(loading.confining_stress);
}

double Config::meanSquareRadius() const {
  const double r_min = sample.radius_min;
  const double r_max = sample.radius_max;
  const double uniform =
      (r_max == r_min) ? r_min * r_min
                       : (r_max * r_max * r_max - r_min * r_min * r_min) / (3.0 * (r_max - r_min));
  const double rescale = sample.mean_radius / (0.5 * (r_min + r_max));
  return rescale * rescale * uniform;
}

double Config::boxArea() const {
  return static_cast<double>(sample.particles) * pi * meanSquareRadius() / (1.0 - sample.porosity);
}

double Config::boxWidth() const {
  return std::sqrt(boxArea() / sample.aspect_ratio);
}

double Config::boxHeight() const {
  return sample.aspect_ratio * boxWidth();
}

double Config::placementSolidFraction() const {
  return (1.0 - sample.porosity) / (preparation.initial_scale * preparation.initial_scale);
}

double Config::meanMass() const {
  return sample.mean_mass_over_stiffness * contact.normal_stiffness; // [s^2] [N/m] (1 s)^2 = kg
}

double Config::solidDensity() const {
  return meanMass() / (pi * meanSquareRadius());
}

double Config::scaledStrainRate() const {
  return kernels::scaledStrainRate(loading.strain_rate, sample.mean_mass_over_stiffness);
}

double Config::referenceKineticEnergy() const {
  const double platen_speed = boxHeight() * loading.strain_rate;
  return kernels::referenceKineticEnergy(static_cast<double>(sample.particles), meanMass(),
                                         platen_speed);
}

std::vector<std::string> differingKeys(const Config& a, const Config& b) {
  std::vector<std::string> keys;
  for (const auto& entry : detail::keyEntries())
    if (!detail::sameValue(entry.get(a), entry.get(b))) keys.push_back(entry.info.key);
  return keys;
}

} // namespace gavel::host
