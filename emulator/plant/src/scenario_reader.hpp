// SPDX-License-Identifier: MIT
#pragma once
// The strict YAML reader shared by the scenario loader's files (scenario.cpp, the patient's
// section in scenario_patient.cpp): file/line/key messages, unknown and duplicate keys.
// Internal to emulator/plant.

#include <yaml-cpp/yaml.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <initializer_list>
#include <set>
#include <string>
#include <utility>

#include "halemu/emu/scenario.hpp"

namespace halemu::emu::scenario_yaml {
inline constexpr double kRadPerDeg = M_PI / 180.0;

inline std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

/// Where the scenario came from, for messages and relative paths.
struct Source {
  std::string name;
  std::filesystem::path dir;
};

inline std::string Where(const Source& src, const YAML::Mark& mark) {
  if (mark.is_null()) return src.name;
  return src.name + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

[[noreturn]] inline void Fail(const Source& src, const YAML::Mark& mark, const std::string& key,
                       const std::string& what) {
  throw ScenarioError(Where(src, mark) + ": " + key + ": " + what);
}

inline const char* KindName(const YAML::Node& n) {
  switch (n.Type()) {
    case YAML::NodeType::Map:
      return "a map";
    case YAML::NodeType::Sequence:
      return "a list";
    case YAML::NodeType::Null:
      return "nothing";
    case YAML::NodeType::Scalar:
      return "a scalar";
    default:
      return "an undefined node";
  }
}

inline const YAML::Node& EmptyMap() {
  static const YAML::Node kEmpty(YAML::NodeType::Map);
  return kEmpty;
}

/// A YAML map read strictly: every getter marks its key as known; Done() rejects the rest.
class StrictMap {
 public:
  StrictMap(const Source& src, const YAML::Node& node, std::string path, const YAML::Mark& mark)
      : src_(&src), node_(node), path_(std::move(path)), mark_(mark) {
    if (node_ && !node_.IsNull() && !node_.IsMap()) {
      Fail(*src_, node_.Mark(), path_.empty() ? "<top level>" : path_,
           std::string("expected a map, got ") + KindName(node_));
    }
    // duplicate keys are errors (yaml-cpp keeps the first silently)
    if (node_ && node_.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : node_) {
        if (!kv.first.IsScalar()) Fail(*src_, kv.first.Mark(), path_, "keys must be plain names");
        if (!seen.insert(kv.first.Scalar()).second) {
          Fail(*src_, kv.first.Mark(), Key(kv.first.Scalar()), "duplicate key");
        }
      }
    }
  }
  std::string Key(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  const YAML::Mark& Mark() const { return mark_; }
  /// The value under key, or an undefined node (false in a boolean context) when absent.
  /// Const lookups only: yaml-cpp's non-const operator[] inserts the key.
  YAML::Node Raw(const std::string& key) {
    known_.insert(key);
    const YAML::Node& map = (node_ && node_.IsMap()) ? node_ : EmptyMap();
    return map[key];
  }
  bool Has(const std::string& key) { return static_cast<bool>(Raw(key)); }
  /// A number in [lo, hi] (unit for messages), or def when absent.
  double Number(const std::string& key, double def, double lo, double hi, const char* unit) {
    const YAML::Node n = Raw(key);
    if (!n) return def;
    const std::string range = "[" + Num(lo) + ", " + Num(hi) + "] " + unit;
    double v = 0.0;
    bool ok = n.IsScalar();
    if (ok) {
      try {
        v = n.as<double>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok) {
      Fail(*src_, n.Mark(), Key(key),
           "expected a number in " + range + ", got " +
               (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(KindName(n))));
    }
    if (!std::isfinite(v) || v < lo || v > hi) {
      Fail(*src_, n.Mark(), Key(key), n.Scalar() + " out of range " + range);
    }
    return v;
  }
  /// A whole number in [lo, hi].
  uint64_t Unsigned(const std::string& key, uint64_t def, uint64_t lo, uint64_t hi) {
    const YAML::Node n = Raw(key);
    if (!n) return def;
    const std::string range = "[" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
    uint64_t v = 0;
    bool ok = n.IsScalar() && !n.Scalar().empty() && n.Scalar()[0] != '-';
    if (ok) {
      try {
        v = n.as<uint64_t>();
      } catch (const YAML::Exception&) {
        ok = false;
      }
    }
    if (!ok) {
      Fail(*src_, n.Mark(), Key(key),
           "expected a whole number in " + range + ", got " +
               (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(KindName(n))));
    }
    if (v < lo || v > hi) Fail(*src_, n.Mark(), Key(key), n.Scalar() + " out of range " + range);
    return v;
  }
  bool Bool(const std::string& key, bool def) {
    const YAML::Node n = Raw(key);
    if (!n) return def;
    if (n.IsScalar() && (n.Scalar() == "true" || n.Scalar() == "false"))
      return n.Scalar() == "true";
    Fail(*src_, n.Mark(), Key(key),
         "expected true or false, got " +
             (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(KindName(n))));
  }
  std::string String(const std::string& key, const std::string& def) {
    const YAML::Node n = Raw(key);
    if (!n) return def;
    if (!n.IsScalar()) {
      Fail(*src_, n.Mark(), Key(key), std::string("expected text, got ") + KindName(n));
    }
    return n.Scalar();
  }
  /// One of the allowed words.
  std::string Choice(const std::string& key, const std::string& def,
                     std::initializer_list<const char*> allowed) {
    const YAML::Node n = Raw(key);
    std::string list;
    for (const char* a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    if (!n) {
      if (def.empty()) Fail(*src_, mark_, Key(key), "missing; one of: " + list);
      return def;
    }
    if (n.IsScalar()) {
      for (const char* a : allowed) {
        if (n.Scalar() == a) return a;
      }
    }
    Fail(*src_, n.Mark(), Key(key),
         "expected one of: " + list + "; got " +
             (n.IsScalar() ? "'" + n.Scalar() + "'" : std::string(KindName(n))));
  }
  /// Nested map (absent -> empty map).
  StrictMap Sub(const std::string& key) {
    const YAML::Node n = Raw(key);
    return StrictMap(*src_, n, Key(key), n ? n.Mark() : mark_);
  }
  /// A list (absent -> empty node).
  YAML::Node List(const std::string& key) {
    const YAML::Node n = Raw(key);
    if (n && !n.IsNull() && !n.IsSequence()) {
      Fail(*src_, n.Mark(), Key(key), std::string("expected a list, got ") + KindName(n));
    }
    return n;
  }
  /// A fixed-size list of numbers in [lo, hi].
  template <std::size_t N>
  std::array<double, N> Numbers(const std::string& key, const std::array<double, N>& def, double lo,
                                double hi, const char* unit) {
    const YAML::Node n = Raw(key);
    if (!n) return def;
    if (!n.IsSequence() || n.size() != N) {
      Fail(*src_, n.Mark(), Key(key),
           "expected a list of " + std::to_string(N) + " numbers in [" + Num(lo) + ", " + Num(hi) +
               "] " + unit);
    }
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      const YAML::Node e = n[i];
      double v = 0.0;
      bool ok = e.IsScalar();
      if (ok) {
        try {
          v = e.as<double>();
        } catch (const YAML::Exception&) {
          ok = false;
        }
      }
      if (!ok || !std::isfinite(v) || v < lo || v > hi) {
        Fail(*src_, e.Mark(), Key(key) + "[" + std::to_string(i) + "]",
             (e.IsScalar() ? "'" + e.Scalar() + "'" : std::string(KindName(e))) +
                 " is not a number in [" + Num(lo) + ", " + Num(hi) + "] " + unit);
      }
      out[i] = v;
    }
    return out;
  }
  /// Rejects every key no getter asked for.
  void Done() const {
    if (!node_ || !node_.IsMap()) return;
    for (const auto& kv : node_) {
      const std::string& k = kv.first.Scalar();
      if (known_.count(k) == 0) {
        std::string list;
        for (const std::string& a : known_) list += (list.empty() ? "" : ", ") + a;
        Fail(*src_, kv.first.Mark(), Key(k), "unknown key (allowed here: " + list + ")");
      }
    }
  }

 private:
  const Source* src_;
  YAML::Node node_;
  std::string path_;
  YAML::Mark mark_;
  std::set<std::string> known_;
};

/// The `patient` section (docs/scenarios.md, "patient"): scenario_patient.cpp.
void ParsePatient(const Source& src, StrictMap m, PatientParams* p);

/// The `bars` section (docs/scenarios.md, "bars"): scenario_bars.cpp. Grip steps need the
/// 3-D body (body_3d).
void ParseBars(const Source& src, StrictMap m, bool body_3d, BarsSpec* b);

}  // namespace halemu::emu::scenario_yaml
