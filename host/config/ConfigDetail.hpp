#pragma once
/// \file ConfigDetail.hpp
/// Internals of the configuration layer shared by its .cpp files: typed values and the key
/// table with its accessors. Not part of the interface.
#include "core/QuotedString.hpp"
#include "host/config/Config.hpp"
#include "host/config/ConfigKeys.hpp"
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <variant>
#include <vector>

namespace gavel::host::detail {

/// A typed configuration value. RealOrCalibrate keys hold a double or the string "calibrate".
using Value = std::variant<bool, std::int64_t, double, std::string, std::vector<std::int64_t>,
                           std::vector<double>>;

struct KeyEntry {
  KeyInfo info;
  std::function<Value(const Config&)> get;        ///< the resolved value
  std::function<void(Config&, const Value&)> put; ///< stores a value of the key's kind
};

/// The key table with accessors, in configKeys() order.
const std::vector<KeyEntry>& keyEntries();
const KeyEntry* findEntry(const std::string& key);

/// A value as it would be written in TOML: 3, 0.15, true, "dense", [0, 1].
std::string formatValue(const Value& value);

/// Why `value` (already of the key's kind) is outside the key's range: "must be ..., got ...",
/// or nothing when it is allowed.
std::optional<std::string> rangeProblem(const KeyInfo& info, const Value& value);

/// Bitwise equality of two values (doubles by their bits).
bool sameValue(const Value& a, const Value& b);

/// Text echoed in a message, cut to a readable length: the first 200 characters, then
/// "... (N characters in all)".
std::string clipped(const std::string& text);

/// The closest known key for an unknown one ("did you mean ...?"), or "".
std::string suggestKey(const std::string& unknown);

/// The Config built from one row of the preset table (Presets.cpp).
const std::vector<PresetInfo>& presetTable();

} // namespace gavel::host::detail
