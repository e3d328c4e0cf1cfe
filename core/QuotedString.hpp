#pragma once
/// \file QuotedString.hpp
/// One quoting of text for the two formats gavel writes strings in: the result is a valid TOML
/// basic string and a valid JSON string (RFC 8259) with the same meaning.
#include <string>

namespace gavel {

/// `text` in double quotes: `"` and `\` escaped, \b \t \n \f \r by their short escapes, every
/// other control character (below 0x20, and 0x7f) as \u00XX; all else, UTF-8 included, as is.
std::string quotedString(const std::string& text);

} // namespace gavel
