// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <string_view>

/// A string or a number as JSON writes it, for text that is not a JSON document (messages,
/// command lines); the documents themselves are nlohmann-json's (json.hpp). Strings are escaped so that the text may also sit inside an
/// HTML <script> element ("</" is written "<\/", which JSON reads back as "</").
namespace halemu::emu::json {

/// A JSON string literal: quotes, backslash, \n \r \t and other control characters (as \u00XX)
/// escaped, "</" as "<\/"; other bytes (UTF-8 included) as they are.
std::string Str(std::string_view s);

/// A number with `digits` significant digits (printf %.*g, 1..17); NaN and infinities as null
/// (JSON has neither).
std::string Num(double v, int digits = 9);

/// "true" / "false".
inline std::string Bool(bool b) { return b ? "true" : "false"; }

}  // namespace halemu::emu::json
