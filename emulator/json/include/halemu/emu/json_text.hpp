// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <string_view>
#include <vector>

/// JSON text helpers shared by every JSON writer of the emulator (summary.json, comparison
/// and campaign files, the report pages' embedded data). Strings are escaped so that the text
/// may also sit inside an HTML <script> element ("</" is written "<\/", which JSON reads back
/// as "</").
namespace halemu::emu::json {

/// A JSON string literal: quotes, backslash, \n \r \t and other control characters (as \u00XX)
/// escaped, "</" as "<\/"; other bytes (UTF-8 included) as they are.
std::string Str(std::string_view s);

/// A number with `digits` significant digits (printf %.*g, 1..17); NaN and infinities as null
/// (JSON has neither).
std::string Num(double v, int digits = 9);

/// "true" / "false".
inline std::string Bool(bool b) { return b ? "true" : "false"; }

/// An array of numbers (Num each), items joined by `separator` ("," or ", ").
std::string NumArray(const std::vector<double>& v, int digits = 9,
                     std::string_view separator = ",");

/// Builds a compact object ({"a":1,"b":"x"}) key by key, in insertion order.
class Object {
 public:
  /// Adds `key` with `value`, already JSON text.
  Object& Raw(std::string_view key, const std::string& value);
  /// Adds a number (Num).
  Object& Number(std::string_view key, double v, int digits = 9) {
    return Raw(key, Num(v, digits));
  }
  /// Adds a string (Str).
  Object& String(std::string_view key, std::string_view v) { return Raw(key, Str(v)); }
  /// Adds a boolean.
  Object& Bool(std::string_view key, bool v) { return Raw(key, v ? "true" : "false"); }
  /// The object's text ("{}" when empty).
  std::string Text() const { return first_ ? "{}" : text_ + "}"; }

 private:
  std::string text_;
  bool first_ = true;
};

}  // namespace halemu::emu::json
