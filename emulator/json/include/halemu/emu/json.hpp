// SPDX-License-Identifier: MIT
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

/// halemu's JSON files (summary.json, comparison.json, campaign.json, population.json, the
/// bench figures, trace.units.json) as nlohmann-json documents: built key by key (insertion
/// order kept, so a file reads in the order docs/outputs.md lists it), written with Write /
/// Dump, read back with ReadFile / Parse, whose errors name the file, line and column.
namespace halemu::emu::json {

/// A JSON document that keeps its keys in insertion order.
using Json = nlohmann::ordered_json;

/// A file that is not JSON, or not readable: what() names the file and, for a syntax error,
/// the line and column (nlohmann's message).
class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// `text` parsed; `what` (a file name) heads the error message. Throws JsonError.
Json Parse(const std::string& text, const std::string& what);
/// The file at `path` parsed. Throws JsonError naming it.
Json ReadFile(const std::string& path);
/// ReadFile without the throw: false and *error on failure.
bool TryReadFile(const std::string& path, Json* doc, std::string* error);

/// A number as JSON stores it: NaN and infinities as null (JSON has neither).
inline Json Number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }
/// `v` rounded to `digits` significant digits (1..17), so that the shortest text that reads
/// back as it (nlohmann's) has at most that many: the compact numbers of a long trace.
/// NaN and infinities unchanged.
double Rounded(double v, int digits);
/// A number rounded to `digits` significant digits (Rounded), NaN and infinities as null, a
/// whole number (|v| < 2^53) as an integer: 10, not 10.0, as printf's %g writes it.
Json Number(double v, int digits);

/// `values` as an array of Number(v, digits): the bulk data of the report pages.
Json NumberArray(const std::vector<double>& values, int digits);

/// A value of `doc` that must be a number; null (a NaN as written) and a missing key read as
/// NaN. Throws JsonError naming `what` and the key if it is anything else.
double NumberAt(const Json& doc, const char* key, const std::string& what);

/// Containers to this depth are written one member per line (Dump's default: all).
inline constexpr int kExpandAll = 1000;

/// `doc` as text: containers down to `expand_depth` (0: the document itself) one member per
/// line, `indent` spaces per level, deeper ones on one line with ", " and ": " as Python's
/// json.dumps writes them (indent < 0: all on one line). Scalars as nlohmann writes them:
/// strings in UTF-8 as they are (invalid UTF-8 replaced, not thrown), "</" written "<\/" so
/// the text may also sit inside an HTML <script> element, numbers in their shortest text
/// that reads back the same. No trailing newline.
std::string Dump(const Json& doc, int indent = 2, int expand_depth = kExpandAll);

/// `doc` on one line without blanks ("," and ":" apart, nlohmann's compact text), as a page
/// embeds it in a <script> element: "</" written "<\/", invalid UTF-8 replaced, numbers in
/// their shortest text that reads back the same.
std::string DumpCompact(const Json& doc);

/// Writes `doc` (Dump, then a newline) to `path` through `path`.part and a rename: a reader
/// sees the old file or the whole new one. False if it cannot.
bool WriteFile(const std::string& path, const Json& doc, int indent = 2,
               int expand_depth = kExpandAll);

}  // namespace halemu::emu::json
