// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <string>

#include "halemu/fw/params.hpp"

/// The firmware's parameter file: a YAML map whose keys are the fw::Params field names exactly
/// (units are in the names), arrays as sequences of the field's length, enums by name. Any
/// key may be omitted (its default stays). Strict: an unknown or duplicate key, a wrong type
/// or a wrong array length is an error "FILE:LINE:COL: key: message (allowed ...)"; after
/// loading, fw::ValidateParams must accept the set. Host code (yaml-cpp, exceptions inside).
namespace halemu::fw {

/// Kind of a Params field.
enum class ParamType : unsigned char {
  kFloat,          ///< float (YAML number, finite)
  kUint32,         ///< uint32_t (YAML integer 0..4294967295)
  kUint16,         ///< uint16_t (YAML integer 0..65535)
  kBool,           ///< bool (true / false)
  kLoadShareRule,  ///< LoadShareRule by name: half / measured
  kFloatArray,     ///< std::array<float, count>
};

/// One row of the field table.
struct ParamField {
  const char* name;  ///< the fw::Params member name (also the YAML key)
  ParamType type;    ///< its kind
  size_t offset;     ///< offsetof(Params, member)
  size_t count;      ///< array length (1 for scalars)
};

/// The field table: every fw::Params member, in declaration order.
const ParamField* ParamFields();
/// Number of rows of ParamFields().
size_t ParamFieldCount();
/// The row named `name`, or nullptr.
const ParamField* FindParamField(const std::string& name);

/// Parses `text` (the contents of the file named `file` in messages) over `*params` (which
/// holds the defaults to keep for omitted keys), then validates the result. Returns true,
/// or false with *error = "FILE:LINE:COL: key: message (allowed ...)".
bool ParseParamsYaml(const std::string& text, const std::string& file, Params* params,
                     std::string* error);

/// Reads and parses the file `path` (see ParseParamsYaml); a missing or unreadable file is
/// an error naming the path.
bool LoadParamsFile(const std::string& path, Params* params, std::string* error);

/// `params` as a parameter file (every field, in declaration order; floats in the
/// shortest text that reads back bit for bit).
std::string FormatParamsYaml(const Params& params);

}  // namespace halemu::fw
