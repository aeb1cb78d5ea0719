// SPDX-License-Identifier: MIT
#include "halemu/emu/json_text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

namespace halemu::emu::json {

std::string Str(std::string_view s) {
  // nlohmann's escape (quotes, backslash, control characters; invalid UTF-8 replaced), then
  // "</" as "<\/" for an HTML <script>
  const std::string text =
      nlohmann::json(std::string(s)).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  std::string out;
  out.reserve(text.size() + 2);
  for (std::size_t i = 0; i < text.size(); ++i) {
    out += text[i];
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') out += '\\';
  }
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

}  // namespace halemu::emu::json
