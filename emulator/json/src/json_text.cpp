// SPDX-License-Identifier: MIT
#include "halemu/emu/json_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

namespace halemu::emu::json {

std::string Str(std::string_view s) {
  std::string out;
  out.reserve(s.size() + 2);
  out += '"';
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
        // "</" would end an HTML <script> element holding this text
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
  out += '"';
  return out;
}

std::string Num(double v, int digits) {
  if (!std::isfinite(v)) return "null";
  // printf's "%.*g" (std::to_chars with a precision is specified as it), a third of its cost:
  // a run's report data formats every trace number once (~2 million for a 36 s run)
  char buf[40];
  const std::to_chars_result r = std::to_chars(buf, buf + sizeof buf, v,
                                               std::chars_format::general, digits < 1 ? 1 : digits);
  if (r.ec != std::errc()) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);  // > 40 characters: cannot happen at <= 17
    return buf;
  }
  return std::string(buf, static_cast<size_t>(r.ptr - buf));
}

std::string NumArray(const std::vector<double>& v, int digits, std::string_view separator) {
  std::string out;
  out.reserve(v.size() * 8 + 2);
  out += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i) out += separator;
    out += Num(v[i], digits);
  }
  out += ']';
  return out;
}

Object& Object::Raw(std::string_view key, const std::string& value) {
  text_ += first_ ? "{" : ",";
  text_ += Str(key) + ":" + value;
  first_ = false;
  return *this;
}

}  // namespace halemu::emu::json
