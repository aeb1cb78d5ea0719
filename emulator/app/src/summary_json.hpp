// SPDX-License-Identifier: MIT
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "halemu/emu/json_text.hpp"

/// summary.json's text (docs/outputs.md), built key by key in insertion order with the
/// project's JSON scalars (json::Str, json::Num: emulator/json).
namespace halemu::emu::run {

/// One JSON object, key by key, in insertion order, each key on its own line.
class JsonObject {
 public:
  /// `indent`: the keys' indentation.
  explicit JsonObject(std::string indent = "  ") : indent_(std::move(indent)) {}
  /// A key with JSON text as its value (an object, an array, null).
  JsonObject& Raw(const std::string& key, const std::string& value) {
    text_ += (first_ ? "" : ",") + std::string("\n") + indent_ + json::Str(key) + ": " + value;
    first_ = false;
    return *this;
  }
  JsonObject& Str(const std::string& key, const std::string& v) { return Raw(key, json::Str(v)); }
  JsonObject& Num(const std::string& key, double v) { return Raw(key, json::Num(v)); }
  JsonObject& Int(const std::string& key, long long v) { return Raw(key, std::to_string(v)); }
  JsonObject& Bool(const std::string& key, bool v) { return Raw(key, json::Bool(v)); }
  /// The object; `close_indent` before its closing brace.
  std::string Text(const std::string& close_indent) const {
    return "{" + text_ + "\n" + close_indent + "}";
  }

 private:
  std::string text_;
  std::string indent_;
  bool first_ = true;
};

/// A JSON array of JSON texts, one per line at `indent` ("[]" when empty).
inline std::string JsonArray(const std::vector<std::string>& items, const std::string& indent) {
  if (items.empty()) return "[]";
  std::string s = "[";
  for (size_t i = 0; i < items.size(); ++i) s += (i ? ",\n" : "\n") + indent + items[i];
  return s + "\n" + indent.substr(0, indent.size() >= 2 ? indent.size() - 2 : 0) + "]";
}

}  // namespace halemu::emu::run
