// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>
#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

/// Small JSON text helpers for the report pages (internal). Strings are escaped so that the
/// text can sit inside an HTML <script> element ("</" is written "<\/").
namespace halemu::emu::report::json {

/// A JSON string literal.
inline std::string Str(std::string_view s) {
  std::string out = "\"";
  char prev = 0;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      case '/':
        out += prev == '<' ? "\\/" : "/";
        break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
    prev = ch;
  }
  return out + "\"";
}

/// A number with `digits` significant digits; NaN and infinities as null.
inline std::string Num(double v, int digits = 9) {
  if (!std::isfinite(v)) return "null";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// An array of numbers.
inline std::string NumArray(const std::vector<double>& v, int digits = 9) {
  std::string out;
  out.reserve(v.size() * 8 + 2);
  out += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    out += Num(v[i], digits);
  }
  out += ']';
  return out;
}

/// JSON text (e.g. a file as written) made safe inside <script>: "</" never appears outside
/// a JSON string; inside one "<\/" means the same.
inline std::string ScriptSafe(const std::string& json_text) {
  std::string out;
  out.reserve(json_text.size());
  for (std::size_t i = 0; i < json_text.size(); ++i) {
    out += json_text[i];
    if (json_text[i] == '<' && i + 1 < json_text.size() && json_text[i + 1] == '/') out += '\\';
  }
  return out;
}

/// Builds an object key by key, in insertion order.
class Object {
 public:
  Object& Raw(std::string_view key, const std::string& value) {
    text_ += first_ ? "{" : ",";
    text_ += Str(key) + ":" + value;
    first_ = false;
    return *this;
  }
  Object& Number(std::string_view key, double v, int digits = 9) {
    return Raw(key, Num(v, digits));
  }
  Object& String(std::string_view key, std::string_view v) { return Raw(key, Str(v)); }
  Object& Bool(std::string_view key, bool v) { return Raw(key, v ? "true" : "false"); }
  std::string Text() const { return first_ ? "{}" : text_ + "}"; }

 private:
  std::string text_;
  bool first_ = true;
};

}  // namespace halemu::emu::report::json
