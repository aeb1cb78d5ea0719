// SPDX-License-Identifier: MIT
// Fuzz harness: the scenario loader (emulator/plant ParseScenario) on any text, and the
// firmware configuration halemu writes from it (emulator/app FirmwareConfigYaml).
//
// Properties (docs/scenarios.md, scenario.hpp, "bad input" in the project's standards):
//   - never a crash, a hang or undefined behaviour, whatever the YAML;
//   - bad input is a ScenarioError whose message starts with the file's name (file, line,
//     key, allowed range follow); no other exception escapes;
//   - an accepted scenario holds every documented limit: duration 0.01 .. 86400 s, control
//     period 100 .. 20000 us, physics step 50 .. 5000 us dividing it, wearer 1.2 .. 2.2 m and
//     30 .. 150 kg, chair height 0.30 .. 0.70 m, front edge -0.5 .. 0.3 m, depth 0.2 .. 0.8 m,
//     width 0.2 .. 1.0 m, settle 0 .. 5 s, every number finite; every fault a catalogue row
//     the emulator implements, on one of its targets, in one of its modes, each parameter of
//     the mode present and inside its documented range (docs/faults.md).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <string>
#include <typeinfo>

#include "fuzz_input.hpp"
#include "halemu/emu/app/firmware_config.hpp"
#include "halemu/emu/fault_spec.hpp"
#include "halemu/emu/scenario.hpp"

namespace {

namespace emu = halemu::emu;

// the name in messages: a folder that does not exist, so no relative path resolves to a file
constexpr char kSource[] = "/nonexistent-halemu-fuzz/fuzz.yaml";

void InRange(const char* what, double v, double lo, double hi) {
  FUZZ_CHECK(std::isfinite(v) && v >= lo && v <= hi, "accepted %s = %.17g outside [%g, %g]",
             what, v, lo, hi);
}

void CheckAccepted(const emu::Scenario& s) {
  InRange("duration_s", s.duration_s, 0.01, 86400.0);
  InRange("control_period_us", static_cast<double>(s.control_period_us), 100.0, 20000.0);
  InRange("physics_step_us", static_cast<double>(s.physics_step_us), 50.0, 5000.0);
  FUZZ_CHECK(s.physics_step_us > 0 && s.control_period_us % s.physics_step_us == 0,
             "physics step %llu does not divide the control period %llu",
             static_cast<unsigned long long>(s.physics_step_us),
             static_cast<unsigned long long>(s.control_period_us));
  InRange("wearer.height_m", s.wearer.height_m, 1.2, 2.2);
  InRange("wearer.mass_kg", s.wearer.mass_kg, 30.0, 150.0);
  InRange("chair.height_m", s.chair.height_m, 0.30, 0.70);
  InRange("chair.front_edge_x_m", s.chair.front_edge_x_m, -0.5, 0.3);
  InRange("chair.depth_m", s.chair.depth_m, 0.2, 0.8);
  InRange("chair.width_m", s.chair.width_m, 0.2, 1.0);
  InRange("start.settle_s", s.start.settle_s, 0.0, 5.0);
  FUZZ_CHECK(std::isfinite(s.start.knee_rad) && std::isfinite(s.start.trunk_rad),
             "start angles not finite");
  // every accepted fault is a catalogue row the emulator implements, on one of that row's
  // target kinds, in one of its modes, with every parameter of that mode present and inside
  // its documented range (converted to SI), and a duration that is positive or "to the end"
  for (const emu::FaultSpec& f : s.faults) {
    const emu::FaultRowDef* row = emu::FindFaultRow(f.id);
    FUZZ_CHECK(row != nullptr, "accepted fault id '%s' is not in the catalogue", f.id.c_str());
    bool kind_ok = false;
    for (const emu::FaultTargetKind k : row->targets) kind_ok = kind_ok || k == f.target_kind;
    FUZZ_CHECK(kind_ok, "accepted fault %s on a target kind its row does not have", f.id.c_str());
    const emu::FaultModeDef* mode = nullptr;
    for (const emu::FaultModeDef& m : row->modes) {
      if (f.mode == m.mode) mode = &m;
    }
    FUZZ_CHECK(mode != nullptr, "accepted fault %s in mode '%s' its row does not have",
               f.id.c_str(), f.mode.c_str());
    for (const emu::FaultParamDef& d : mode->params) {
      const auto it = f.params.find(d.name);
      FUZZ_CHECK(it != f.params.end(), "accepted fault %s without its parameter %s",
                 f.id.c_str(), d.name);
      // (a parameter whose default depends on the target is resolved at injection)
      if (std::isnan(it->second) && std::isnan(d.def)) continue;
      if (!d.words.empty()) {
        InRange(d.name, it->second, 0.0, static_cast<double>(d.words.size() - 1));
      } else if (std::isfinite(d.lo) && std::isfinite(d.hi)) {
        // (the file-unit range converted to SI, with the conversion's rounding allowed)
        const double lo = std::fmin(d.lo * d.to_si, d.hi * d.to_si);
        const double hi = std::fmax(d.lo * d.to_si, d.hi * d.to_si);
        const double tol = 1e-9 * std::fmax(1.0, std::fmax(std::fabs(lo), std::fabs(hi)));
        InRange(d.name, it->second, lo - tol, hi + tol);
      }
    }
    FUZZ_CHECK(f.duration_s > 0.0, "accepted fault %s with duration %g", f.id.c_str(),
               f.duration_s);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size > 16384) return 0;  // a scenario is a few kB; longer inputs only slow the search
  const std::string text(reinterpret_cast<const char*>(data), size);
  emu::Scenario s;
  try {
    s = emu::ParseScenario(text, kSource);
  } catch (const emu::ScenarioError& e) {
    const std::string what = e.what();
    FUZZ_CHECK(what.rfind(kSource, 0) == 0, "the message does not name the file: %s",
               what.c_str());
    return 0;
  } catch (const std::exception& e) {
    FUZZ_CHECK(false, "ParseScenario threw a %s, not a ScenarioError: %s", typeid(e).name(),
               e.what());
  }
  CheckAccepted(s);
  // the firmware configuration: the overrides as a YAML map (a params file would have to
  // exist: the source folder does not, so a params_file key fails with a ScenarioError)
  try {
    (void)emu::FirmwareConfigYaml(s);
  } catch (const emu::ScenarioError&) {
    return 0;
  } catch (const std::exception& e) {
    FUZZ_CHECK(false, "FirmwareConfigYaml threw a %s, not a ScenarioError: %s",
               typeid(e).name(), e.what());
  }
  return 0;
}
