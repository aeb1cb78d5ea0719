// SPDX-License-Identifier: MIT
#include "halemu/emu/app/firmware_config.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "halemu/fw/app/params_file.hpp"

namespace halemu::emu {
namespace {

std::string Where(const Scenario& sc, const std::string& key) {
  std::string where = sc.source;
  const auto it = sc.firmware.override_lines.find(key);
  if (it != sc.firmware.override_lines.end()) where += ":" + std::to_string(it->second);
  return where;
}

/// Checks text (the generated firmware.yaml, one entry a line from line 2: entries[i] at
/// line i + 2) with the firmware's own parser; a refusal is reported where the value came
/// from: the scenario's override line, else the params file's line of that key.
void CheckWithFirmwareParser(const Scenario& sc, const std::string& text,
                             const std::vector<std::pair<std::string, YAML::Node>>& entries,
                             const std::vector<bool>& from_override) {
  halemu::fw::Params params = halemu::fw::DefaultParams();
  std::string error;
  const std::string kName = "firmware.yaml";
  if (halemu::fw::ParseParamsYaml(text, kName, &params, &error)) return;
  // "firmware.yaml:LINE:COL: key: message"
  std::string where = sc.source + ": firmware";
  std::string message = error;
  if (error.rfind(kName + ":", 0) == 0) {
    const char* p = error.c_str() + kName.size() + 1;
    char* end = nullptr;
    const long line = std::strtol(p, &end, 10);
    if (end != p && *end == ':') {
      char* col_end = nullptr;
      std::strtol(end + 1, &col_end, 10);
      const char* rest = (*col_end == ':') ? col_end + 1 : end + 1;
      while (*rest == ' ') ++rest;
      message = rest;
      const long index = line - 2;
      if (index >= 0 && index < static_cast<long>(entries.size())) {
        const std::string& key = entries[static_cast<size_t>(index)].first;
        if (from_override[static_cast<size_t>(index)]) {
          where = Where(sc, key) + ": firmware.overrides";
        } else {
          const YAML::Mark mark = entries[static_cast<size_t>(index)].second.Mark();
          where = sc.firmware.params_file +
                  (mark.is_null() ? "" : ":" + std::to_string(mark.line + 1)) +
                  ": firmware.params_file";
        }
      }
    }
  }
  throw ScenarioError(where + ": " + message);
}

}  // namespace

std::vector<std::string> FirmwareMonitorArgs(bool lockstep, int sync_timeout_ms,
                                             const std::vector<std::string>& firmware_args) {
  std::vector<std::string> args;
  if (!lockstep) return args;
  auto given = [&](const std::string& flag) {
    for (const std::string& a : firmware_args) {
      if (a == flag || a.rfind(flag + "=", 0) == 0) return true;
    }
    return false;
  };
  if (!given("--sync-timeout-ms")) {
    args.emplace_back("--sync-timeout-ms");
    args.emplace_back(
        std::to_string(sync_timeout_ms > 0 ? sync_timeout_ms : kLockstepSyncTimeoutMs));
  }
  if (!given("--watchdog-ms")) {
    args.emplace_back("--watchdog-ms");
    args.emplace_back(std::to_string(kLockstepWatchdogMs));
  }
  return args;
}

std::string FirmwareConfigYaml(const Scenario& sc, bool check_with_hal_firmware) {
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
  std::vector<bool> from_override;
  for (const auto& e : entries) from_override.push_back(sc.firmware.overrides.count(e.first) != 0);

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
  if (!has_period) {
    entries.emplace_back("control_period_us", YAML::Node(sc.control_period_us));
    from_override.push_back(false);
  }

  // emit, one key per line
  YAML::Emitter out;
  out << YAML::BeginMap;
  for (const auto& [key, value] : entries) out << YAML::Key << key << YAML::Value << value;
  out << YAML::EndMap;
  std::string text = "# firmware configuration written by halemu run from " + sc.source +
                     " (firmware.params_file + firmware.overrides)\n";
  text += out.c_str();
  text += "\n";
  if (check_with_hal_firmware) CheckWithFirmwareParser(sc, text, entries, from_override);
  return text;
}

}  // namespace halemu::emu
