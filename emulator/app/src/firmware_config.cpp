// SPDX-License-Identifier: MIT
#include "halemu/emu/app/firmware_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace halemu::emu {
namespace {

std::string Where(const Scenario& sc, const std::string& key) {
  std::string where = sc.source;
  const auto it = sc.firmware.override_lines.find(key);
  if (it != sc.firmware.override_lines.end()) where += ":" + std::to_string(it->second);
  return where;
}

}  // namespace

std::string FirmwareConfigYaml(const Scenario& sc) {
  // the params file's map, in file order
  std::vector<std::pair<std::string, YAML::Node>> entries;
  const std::string& file = sc.firmware.params_file;
  if (!file.empty()) {
    YAML::Node root;
    try {
      root = YAML::LoadFile(file);
    } catch (const YAML::BadFile&) {
      throw ScenarioError(sc.source + ": firmware.params_file: cannot read '" + file + "'");
    } catch (const YAML::Exception& e) {
      throw ScenarioError(file + ":" + std::to_string(e.mark.line + 1) +
                          ": firmware.params_file: not valid YAML: " + e.msg);
    }
    if (root && !root.IsNull()) {
      if (!root.IsMap()) {
        throw ScenarioError(file +
                            ": firmware.params_file: expected a map of parameter names "
                            "to values at the top level");
      }
      for (const auto& kv : root) entries.emplace_back(kv.first.Scalar(), kv.second);
    }
  }

  // the overrides replace or extend it (scalars, as written)
  for (const auto& [key, text] : sc.firmware.overrides) {
    YAML::Node value;
    try {
      value = YAML::Load(text);
    } catch (const YAML::Exception& e) {
      throw ScenarioError(Where(sc, key) + ": firmware.overrides." + key + ": " + e.msg);
    }
    bool replaced = false;
    for (auto& e : entries) {
      if (e.first == key) {
        e.second = value;
        replaced = true;
      }
    }
    if (!replaced) entries.emplace_back(key, value);
  }

  // the control period is the scenario's: check it, or state it
  bool has_period = false;
  for (const auto& e : entries) {
    if (e.first != "control_period_us") continue;
    has_period = true;
    bool ok = false;
    try {
      ok = e.second.IsScalar() && e.second.as<uint64_t>() == sc.control_period_us;
    } catch (const YAML::Exception&) {
      ok = false;
    }
    if (!ok) {
      throw ScenarioError(Where(sc, "control_period_us") +
                          ": firmware control_period_us must equal the scenario's "
                          "control_period_us (" +
                          std::to_string(sc.control_period_us) +
                          " us): the emulator's lockstep period");
    }
  }
  if (!has_period) entries.emplace_back("control_period_us", YAML::Node(sc.control_period_us));

  // emit, one key per line
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& [key, value] : entries) out << YAML::Key << key << YAML::Value << value;
  out << YAML::EndMap;
  std::string text = "# firmware configuration written by halemu run from " + sc.source +
                     " (firmware.params_file + firmware.overrides)\n";
  text += out.c_str();
  text += "\n";
  return text;
}

}  // namespace halemu::emu
