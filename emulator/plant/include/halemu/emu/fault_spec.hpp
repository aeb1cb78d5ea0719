// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

/// One requested fault injection, as the scenario's `faults:` list or `halemu run --fault`
/// gives it (docs/faults.md), parsed strictly by the scenario loader, and the catalogue of
/// the rows the emulator can apply (fault id, modes, targets, parameters with ranges).
namespace halemu::emu {

/// What kind of thing a fault breaks.
enum class FaultTargetKind : uint8_t {
  kUnit,     ///< a power unit / its pot: index 0..5 (side * 3 + joint)
  kShoe,     ///< a shoe node: index = side
  kAccel,    ///< the accelerometer node
  kEstop,    ///< the therapist's e-stop panel
  kCommand,  ///< the torque command frames of one leg: index = side
  kAll,      ///< every power unit and sensor node (power faults)
  kWearer,   ///< the wearer (arms, trunk)
  kKnee,     ///< a knee for a spasm: index 0 left, 1 right, 2 both
  kChair,    ///< the chair
};

/// When a fault starts.
enum class FaultTriggerKind : uint8_t {
  kAtTime,      ///< at simulated time at_s
  kOnPhase,     ///< after_s after the firmware's telemetry first shows `phase`
  kJointBelow,  ///< after_s after joint `joint`'s true angle is first below angle_rad
  kJointAbove,  ///< ... first above angle_rad
};

/// A fault's trigger.
struct FaultTrigger {
  FaultTriggerKind kind = FaultTriggerKind::kAtTime;
  double at_s = 0.0;       ///< kAtTime: s, 0..3600
  int phase = 0;           ///< kOnPhase: firmware phase 0..15
  int joint = 0;           ///< kJoint*: unit index 0..5
  double angle_rad = 0.0;  ///< kJoint*: threshold, rad
  double after_s = 0.0;    ///< delay after the condition first holds, s (kOnPhase, kJoint*)
};

/// One fault to inject. Parameters are SI (degrees, ms and g converted at load); every
/// parameter of the row's mode is present (the default when the file does not give it).
struct FaultSpec {
  std::string id;      ///< catalogue row, "S2"
  std::string mode;    ///< the row's form ("open", "dropout", ...); "" for a one-form row
  std::string target;  ///< as written: "knee_l", "shoe_r", "cmd_l", "all", ...
  FaultTargetKind target_kind = FaultTargetKind::kUnit;
  int target_index = 0;  ///< unit index, side, or knee selector (see FaultTargetKind)
  FaultTrigger trigger;
  double duration_s = std::numeric_limits<double>::infinity();  ///< inf: to the end
  std::map<std::string, double> params;                         ///< name (file key) -> SI value
  /// The fault as a `--fault` argument (key=value,...), in the file's units: replays it.
  std::string text;
  std::string source;  ///< file or "--fault N"
  int line = 0;        ///< line in source (0: command line)
  /// The parameter `name` (must exist in the row's mode; NaN otherwise).
  double Param(const std::string& name) const;
  /// "S2@knee_l" (summary and verdict names).
  std::string Label() const;
};

/// One parameter of a catalogue row: file key, unit, range and default (file units), the
/// factor to SI, or a list of words stored as their index.
struct FaultParamDef {
  const char* name;
  const char* unit;  ///< file unit, for messages
  double lo;
  double hi;
  double def;  ///< NaN: "depends on the target" (documented per row)
  double to_si = 1.0;
  std::vector<const char*> words;  ///< non-empty: a word parameter, value = its index
};

/// One form of a row.
struct FaultModeDef {
  const char* mode;  ///< "" for a row with one form
  std::vector<FaultParamDef> params;
};

/// One catalogue row the emulator implements.
struct FaultRowDef {
  const char* id;
  const char* title;
  std::vector<FaultTargetKind> targets;
  std::vector<FaultModeDef> modes;  ///< the first is the default mode
};

/// Every row the emulator can inject (docs/faults.md).
const std::vector<FaultRowDef>& FaultCatalogue();
/// The row of `id`, or nullptr.
const FaultRowDef* FindFaultRow(const std::string& id);
/// Catalogue rows that exist in the specification but cannot be injected, with the reason.
const std::map<std::string, std::string>& UnsupportedFaultRows();
/// Resolves a target name for `kinds`; false if it is none of them. *index as in FaultSpec.
bool ResolveFaultTarget(const std::string& name, const std::vector<FaultTargetKind>& kinds,
                        FaultTargetKind* kind, int* index);
/// The target names allowed for `kinds`, comma-separated (messages).
std::string FaultTargetNames(const std::vector<FaultTargetKind>& kinds);

}  // namespace halemu::emu
