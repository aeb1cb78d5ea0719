// SPDX-License-Identifier: MIT
#include "halemu/emu/json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace halemu::emu::json {

Json Parse(const std::string& text, const std::string& what) {
  try {
    return Json::parse(text);
  } catch (const Json::parse_error& e) {
    // nlohmann's message says "at line L, column C" (its byte offset otherwise)
    throw JsonError(what + ": not JSON: " + e.what());
  }
}

Json ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw JsonError(path + ": cannot read it");
  std::ostringstream text;
  text << in.rdbuf();
  return Parse(text.str(), path);
}

bool TryReadFile(const std::string& path, Json* doc, std::string* error) {
  try {
    *doc = ReadFile(path);
    return true;
  } catch (const JsonError& e) {
    if (error != nullptr) *error = e.what();
    return false;
  }
}

double Rounded(double v, int digits) {
  if (!std::isfinite(v) || v == 0.0) return v;
  const int d = digits < 1 ? 1 : (digits > 17 ? 17 : digits);
  // through its decimal text at d digits: the nearest double to the rounded decimal
  char buf[40];
  const std::to_chars_result r =
      std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific, d - 1);
  double out = v;
  std::from_chars(buf, r.ptr, out);
  return out;
}

Json Number(double v, int digits) {
  if (!std::isfinite(v)) return Json(nullptr);
  const double r = Rounded(v, digits);
  if (std::fabs(r) < 9007199254740992.0 && r == std::floor(r)) {
    return Json(static_cast<long long>(r));
  }
  return Json(r);
}

Json NumberArray(const std::vector<double>& values, int digits) {
  Json a = Json::array();
  a.get_ref<Json::array_t&>().reserve(values.size());
  for (double v : values) a.push_back(Number(v, digits));
  return a;
}

double NumberAt(const Json& doc, const char* key, const std::string& what) {
  const auto it = doc.find(key);
  if (it == doc.end() || it->is_null()) return std::nan("");
  if (!it->is_number()) {
    throw JsonError(what + ": \"" + key + "\" must be a number, is " + it->dump());
  }
  return it->get<double>();
}

namespace {

// a scalar, or a container on one line (", " and ": " apart)
void DumpInline(const Json& v, std::string* out) {
  if (v.is_object()) {
    *out += '{';
    bool first = true;
    for (auto it = v.begin(); it != v.end(); ++it) {
      if (!first) *out += ", ";
      first = false;
      *out += Json(it.key()).dump(-1, ' ', false, Json::error_handler_t::replace);
      *out += ": ";
      DumpInline(it.value(), out);
    }
    *out += '}';
  } else if (v.is_array()) {
    *out += '[';
    for (std::size_t i = 0; i < v.size(); ++i) {
      if (i) *out += ", ";
      DumpInline(v[i], out);
    }
    *out += ']';
  } else {
    *out += v.dump(-1, ' ', false, Json::error_handler_t::replace);
  }
}

void DumpExpanded(const Json& v, int indent, int depth, int expand_depth, std::string* out) {
  const bool container = v.is_object() || v.is_array();
  if (!container || v.empty() || depth > expand_depth || indent < 0) {
    DumpInline(v, out);
    return;
  }
  const std::string inner(static_cast<std::size_t>(indent * (depth + 1)), ' ');
  const std::string outer(static_cast<std::size_t>(indent * depth), ' ');
  *out += v.is_object() ? '{' : '[';
  bool first = true;
  for (auto it = v.begin(); it != v.end(); ++it) {
    *out += first ? "\n" : ",\n";
    first = false;
    *out += inner;
    if (v.is_object()) {
      *out += Json(it.key()).dump(-1, ' ', false, Json::error_handler_t::replace);
      *out += ": ";
    }
    DumpExpanded(it.value(), indent, depth + 1, expand_depth, out);
  }
  *out += '\n';
  *out += outer;
  *out += v.is_object() ? '}' : ']';
}

// "</" only occurs inside strings in JSON text; there "<\/" reads back the same
std::string ScriptSafe(const std::string& text) {
  std::string safe;
  safe.reserve(text.size() + 16);
  for (std::size_t i = 0; i < text.size(); ++i) {
    safe += text[i];
    if (text[i] == '<' && i + 1 < text.size() && text[i + 1] == '/') safe += '\\';
  }
  return safe;
}

}  // namespace

std::string Dump(const Json& doc, int indent, int expand_depth) {
  std::string text;
  DumpExpanded(doc, indent, 0, expand_depth, &text);
  return ScriptSafe(text);
}

std::string DumpCompact(const Json& doc) {
  return ScriptSafe(doc.dump(-1, ' ', false, Json::error_handler_t::replace));
}

bool WriteFile(const std::string& path, const Json& doc, int indent, int expand_depth) {
  const std::string part = path + ".part";
  {
    std::ofstream out(part, std::ios::binary);
    out << Dump(doc, indent, expand_depth) << "\n";
    if (!out) {
      std::remove(part.c_str());
      return false;
    }
  }
  return std::rename(part.c_str(), path.c_str()) == 0;
}

}  // namespace halemu::emu::json
