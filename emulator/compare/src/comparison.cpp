// SPDX-License-Identifier: MIT
// The comparison arithmetic of `halemu compare` (docs/engines.md).
#include "halemu/emu/compare/comparison.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace halemu::emu::compare {

namespace {

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

/// NaN counts as 0 (a floor that could not be measured adds nothing).
double Or0(double v) { return std::isfinite(v) ? v : 0.0; }

/// Pairs a signal's median is taken over: the nominal and at least two perturbed ones.
constexpr std::size_t kMinPairsForMedian = 3;

/// The nominal pair and every perturbed pair of a signal.
std::vector<const Difference*> PairsOf(const SignalResult& s) {
  std::vector<const Difference*> all{&s.nominal};
  for (const Difference& d : s.pairs) all.push_back(&d);
  return all;
}

/// The median of a non-empty list (the mean of the middle two for an even count).
double MedianOf(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

const RunEvent* FindEvent(const RunRecord& run, const std::string& name) {
  if (!run.loaded) return nullptr;
  for (const RunEvent& e : run.summary.events) {
    if (e.name == name) return &e;
  }
  return nullptr;
}

std::optional<bool> FindVerdict(const RunRecord& run, const std::string& name) {
  if (!run.loaded) return std::nullopt;
  if (name == "pass") return run.summary.pass;
  for (const RunVerdict& v : run.summary.verdicts) {
    if (v.name == name) return v.pass;
  }
  return std::nullopt;
}

/// Every run of an engine, repetitions first, then the half-step run.
std::vector<const RunRecord*> AllRuns(const EngineRuns& e) {
  std::vector<const RunRecord*> out;
  for (const RunRecord& r : e.reps) out.push_back(&r);
  out.push_back(&e.half);
  return out;
}

std::string OptBool(const std::optional<bool>& b) { return b ? (*b ? "pass" : "fail") : "absent"; }

}  // namespace

const std::vector<SignalSpec>& ComparedSignals() {
  static const std::vector<SignalSpec> kSignals = [] {
    std::vector<SignalSpec> s;
    const char* const joints[3] = {"hip", "knee", "ankle"};
    const char* const sides[2] = {"l", "r"};
    const char* const pads[3] = {"toe", "ball", "heel"};
    for (const char* side : sides) {
      for (const char* j : joints) {
        s.push_back({std::string("theta_") + j + "_" + side + "_true", "joint_angle"});
      }
    }
    for (const char* side : sides) {
      for (const char* j : joints) {
        s.push_back({std::string("tau_") + j + "_" + side + "_applied", "torque"});
        s.push_back({std::string("tau_") + j + "_" + side + "_cmd", "torque"});
      }
    }
    s.push_back({"x_cop_true", "cop"});
    for (const char* side : sides) {
      for (const char* p : pads) {
        s.push_back({std::string("frf_") + p + "_" + side + "_true", "pad_force"});
      }
    }
    s.push_back({"seat_force", "seat_force"});
    s.push_back({"trunk_angle", "trunk_angle"});
    s.push_back({"com_x", "com"});
    s.push_back({"com_z", "com"});
    return s;
  }();
  return kSignals;
}

Difference CompareColumn(const Trace& a, const Trace& b, const std::string& column) {
  const std::vector<double>* ca = a.Column(column);
  const std::vector<double>* cb = b.Column(column);
  if (!ca) throw CompareError(a.path + ": no column '" + column + "'");
  if (!cb) throw CompareError(b.path + ": no column '" + column + "'");
  Difference d;
  double sum_sq = 0.0, max_abs = -1.0;
  // merge on the scenario clock: rows with the same t (us)
  std::size_t i = 0, j = 0;
  while (i < a.t_us.size() && j < b.t_us.size()) {
    if (a.t_us[i] < b.t_us[j]) {
      ++i;
      continue;
    }
    if (b.t_us[j] < a.t_us[i]) {
      ++j;
      continue;
    }
    const double t_s = static_cast<double>(a.t_us[i]) * 1e-6;
    if (d.common_rows == 0) d.t_begin_s = t_s;
    d.t_end_s = t_s;
    ++d.common_rows;
    const double x = (*ca)[i], y = (*cb)[j];
    const bool fx = std::isfinite(x), fy = std::isfinite(y);
    if (fx && fy) {
      const double diff = x - y;
      sum_sq += diff * diff;
      ++d.samples;
      if (std::fabs(diff) > max_abs) {
        max_abs = std::fabs(diff);
        d.t_max_s = t_s;
      }
    } else if (fx != fy) {
      ++d.defined_in_one;
    }
    ++i;
    ++j;
  }
  if (d.samples > 0) {
    d.rms = std::sqrt(sum_sq / static_cast<double>(d.samples));
    d.max = max_abs;
  }
  return d;
}

double FirstExceedance(const Trace& a, const Trace& b, const std::string& column,
                       double threshold) {
  const std::vector<double>* ca = a.Column(column);
  const std::vector<double>* cb = b.Column(column);
  if (!ca) throw CompareError(a.path + ": no column '" + column + "'");
  if (!cb) throw CompareError(b.path + ": no column '" + column + "'");
  std::size_t i = 0, j = 0;
  while (i < a.t_us.size() && j < b.t_us.size()) {
    if (a.t_us[i] < b.t_us[j]) {
      ++i;
    } else if (b.t_us[j] < a.t_us[i]) {
      ++j;
    } else {
      const double d = (*ca)[i] - (*cb)[j];
      if (std::isfinite(d) && std::fabs(d) > threshold)
        return static_cast<double>(a.t_us[i]) * 1e-6;
      ++i;
      ++j;
    }
  }
  return kNaN;
}

Distribution Distribute(const std::vector<double>& times) {
  Distribution d;
  d.runs = times.size();
  d.times = times;
  std::vector<double> present;
  for (double t : times) {
    if (std::isfinite(t)) present.push_back(t);
  }
  d.present = present.size();
  if (present.empty()) return d;
  std::sort(present.begin(), present.end());
  const double n = static_cast<double>(present.size());
  double sum = 0.0;
  for (double t : present) sum += t;
  d.mean = sum / n;
  d.min = present.front();
  d.max = present.back();
  const std::size_t m = present.size() / 2;
  d.median = present.size() % 2 ? present[m] : 0.5 * (present[m - 1] + present[m]);
  if (present.size() >= 2) {
    double ss = 0.0;
    for (double t : present) ss += (t - d.mean) * (t - d.mean);
    d.std = std::sqrt(ss / (n - 1.0));
  }
  return d;
}

Presence PresenceOf(std::size_t count, std::size_t total) {
  if (count == 0) return Presence::kNone;
  return count >= total ? Presence::kAll : Presence::kSome;
}

const char* PresenceName(Presence p) {
  switch (p) {
    case Presence::kNone:
      return "none";
    case Presence::kSome:
      return "some";
    case Presence::kAll:
      return "all";
  }
  return "?";
}

const char* ResultName(const Comparison& c) {
  if (!c.complete) return "incomplete";
  return c.consistent ? "consistent" : "inconsistent";
}

Comparison Compare(const EngineRuns& a, const EngineRuns& b, const Tolerances& tol) {
  Comparison out;
  const std::array<const EngineRuns*, 2> eng{&a, &b};

  // completeness: every run read, and every run covered the scenario's duration
  out.complete = true;
  for (const EngineRuns* e : eng) {
    for (const RunRecord* r : AllRuns(*e)) {
      if (!r->loaded) {
        out.complete = false;
        out.reasons.push_back("run " + r->id + " has no results: " + r->error);
      } else if (!r->summary.Complete()) {
        out.complete = false;
        out.reasons.push_back("run " + r->id + " stopped at t = " + Fmt(r->summary.sim_time_s) +
                              " s of " + Fmt(r->summary.duration_s) +
                              (r->summary.interrupted ? " (interrupted)" : ""));
      }
    }
  }
  const bool nominal = !a.reps.empty() && !b.reps.empty() && a.reps[0].loaded && b.reps[0].loaded;

  // signals: nominal pair, each engine's dt vs dt/2 floor, the perturbed pairs and spreads
  if (nominal) {
    for (const SignalSpec& spec : ComparedSignals()) {
      SignalResult s;
      s.spec = spec;
      for (const QuantitySpec& q : Quantities()) {
        if (q.name == spec.quantity) s.unit = q.unit;
      }
      const auto tq = tol.signals.find(spec.quantity);
      if (tq == tol.signals.end()) {
        throw CompareError("no tolerance for quantity '" + spec.quantity + "'");
      }
      s.tolerance = tq->second;
      const Trace& ta = a.reps[0].trace;
      const Trace& tb = b.reps[0].trace;
      if (!ta.Column(spec.column) || !tb.Column(spec.column)) {
        s.within = "no data";
        s.consistent = false;
        out.reasons.push_back("signal " + spec.column + ": missing from a trace");
        out.signals.push_back(s);
        continue;
      }
      s.nominal = CompareColumn(ta, tb, spec.column);
      s.t_first_above_tolerance_s = FirstExceedance(ta, tb, spec.column, s.tolerance.max);
      for (int i = 0; i < 2; ++i) {
        const EngineRuns& e = *eng[static_cast<std::size_t>(i)];
        if (e.half.loaded && e.half.trace.Column(spec.column)) {
          s.convergence[static_cast<std::size_t>(i)] =
              CompareColumn(e.reps[0].trace, e.half.trace, spec.column);
        }
        double spread = kNaN;
        for (std::size_t k = 1; k < e.reps.size(); ++k) {
          if (!e.reps[k].loaded || !e.reps[k].trace.Column(spec.column)) continue;
          const double r = CompareColumn(e.reps[k].trace, e.reps[0].trace, spec.column).rms;
          if (std::isfinite(r)) spread = std::isfinite(spread) ? std::max(spread, r) : r;
        }
        s.spread_rms[static_cast<std::size_t>(i)] = spread;
      }
      for (std::size_t k = 1; k < std::min(a.reps.size(), b.reps.size()); ++k) {
        if (a.reps[k].loaded && b.reps[k].loaded && a.reps[k].trace.Column(spec.column) &&
            b.reps[k].trace.Column(spec.column)) {
          s.pairs.push_back(CompareColumn(a.reps[k].trace, b.reps[k].trace, spec.column));
        } else {
          s.pairs.push_back(Difference{});
        }
      }
      // the limit: the stated tolerance, or the engines' own step error if larger
      s.floor.rms = tol.floor_factor * (Or0(s.convergence[0].rms) + Or0(s.convergence[1].rms));
      s.floor.max = tol.floor_factor * (Or0(s.convergence[0].max) + Or0(s.convergence[1].max));
      s.limit.rms = std::max(s.tolerance.rms, s.floor.rms);
      s.limit.max = std::max(s.tolerance.max, s.floor.max);
      // the typical pair: the median of the nominal and perturbed pairs, when there are 3+
      std::vector<double> pair_rms, pair_max;
      for (const Difference* d : PairsOf(s)) {
        if (d->samples == 0 || !std::isfinite(d->rms) || !std::isfinite(d->max)) continue;
        pair_rms.push_back(d->rms);
        pair_max.push_back(d->max);
      }
      if (pair_rms.size() >= kMinPairsForMedian) {
        s.pair_median.rms = MedianOf(pair_rms);
        s.pair_median.max = MedianOf(pair_max);
      }
      const bool median_within = std::isfinite(s.pair_median.rms) &&
                                 s.pair_median.rms <= s.limit.rms &&
                                 s.pair_median.max <= s.limit.max;
      if (s.nominal.samples == 0) {
        s.within = "no data";
        s.consistent = true;
      } else if (s.nominal.rms <= s.tolerance.rms && s.nominal.max <= s.tolerance.max) {
        s.within = "tolerance";
        s.consistent = true;
      } else if (s.nominal.rms <= s.limit.rms && s.nominal.max <= s.limit.max) {
        s.within = "floor";
        s.consistent = true;
      } else if (median_within) {
        s.within = "spread";
        s.consistent = true;
      } else {
        s.within = "exceeds";
        s.consistent = false;
        out.reasons.push_back("signal " + spec.column + ": RMS " + Fmt(s.nominal.rms) + " / max " +
                              Fmt(s.nominal.max) + " " + s.unit +
                              " (at t = " + Fmt(s.nominal.t_max_s) + " s) above the limit " +
                              Fmt(s.limit.rms) + " / " + Fmt(s.limit.max) +
                              (std::isfinite(s.pair_median.rms)
                                   ? ", median pair " + Fmt(s.pair_median.rms) + " / " +
                                         Fmt(s.pair_median.max)
                                   : std::string()));
      }
      out.signals.push_back(s);
    }
  } else {
    out.reasons.push_back("no nominal run of both engines: signals not compared");
  }

  // events: every name any run has, in order of their mean time
  std::vector<std::pair<double, std::string>> names;
  for (const EngineRuns* e : eng) {
    for (const RunRecord* r : AllRuns(*e)) {
      if (!r->loaded) continue;
      for (const RunEvent& ev : r->summary.events) {
        const bool known = std::any_of(names.begin(), names.end(),
                                       [&](const auto& n) { return n.second == ev.name; });
        if (!known) names.emplace_back(ev.t_s, ev.name);
      }
    }
  }
  for (auto& n : names) {
    double sum = 0.0;
    int count = 0;
    for (const EngineRuns* e : eng) {
      for (const RunRecord* r : AllRuns(*e)) {
        if (const RunEvent* ev = FindEvent(*r, n.second)) {
          sum += ev->t_s;
          ++count;
        }
      }
    }
    n.first = count ? sum / count : n.first;
  }
  std::stable_sort(names.begin(), names.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  for (const auto& n : names) {
    EventResult ev;
    ev.name = n.second;
    ev.tolerance_s = tol.event_time_s;
    std::vector<std::string> notes;
    for (std::size_t i = 0; i < 2; ++i) {
      const EngineRuns& e = *eng[i];
      std::vector<double> times;
      for (const RunRecord& r : e.reps) {
        if (!r.loaded) continue;
        const RunEvent* x = FindEvent(r, ev.name);
        times.push_back(x ? x->t_s : kNaN);
      }
      ev.distribution[i] = Distribute(times);
      ev.presence[i] = PresenceOf(ev.distribution[i].present, ev.distribution[i].runs);
      const RunEvent* t0 = e.reps.empty() ? nullptr : FindEvent(e.reps[0], ev.name);
      const RunEvent* th = FindEvent(e.half, ev.name);
      ev.nominal_t_s[i] = t0 ? t0->t_s : kNaN;
      if (t0 && th) {
        ev.convergence_s[i] = std::fabs(t0->t_s - th->t_s);
      } else if ((t0 != nullptr) != (th != nullptr) && e.half.loaded) {
        notes.push_back(e.backend + ": " + (t0 ? "absent" : "present") +
                        " at h/2 (not converged in the step)");
      }
    }
    ev.nominal_difference_s = ev.nominal_t_s[0] - ev.nominal_t_s[1];
    ev.floor_s = tol.floor_factor * (Or0(ev.convergence_s[0]) + Or0(ev.convergence_s[1]));
    const Distribution& d0 = ev.distribution[0];
    const Distribution& d1 = ev.distribution[1];
    if (d0.present > 0 && d1.present > 0) {
      ev.mean_difference_s = d0.mean - d1.mean;
      const double v0 =
          std::isfinite(d0.std) ? d0.std * d0.std / static_cast<double>(d0.present) : 0.0;
      const double v1 =
          std::isfinite(d1.std) ? d1.std * d1.std / static_cast<double>(d1.present) : 0.0;
      ev.standard_error_s = std::sqrt(v0 + v1);
    }
    ev.limit_s =
        std::max(ev.tolerance_s, ev.floor_s) + tol.spread_sigmas * Or0(ev.standard_error_s);
    // consistent: happens in all / some / none of both engines' runs, at the same mean time
    ev.consistent = ev.presence[0] == ev.presence[1];
    if (!ev.consistent) {
      notes.push_back(std::string("in ") + PresenceName(ev.presence[0]) + " " + a.backend +
                      " runs but " + PresenceName(ev.presence[1]) + " " + b.backend + " runs");
    } else if (std::isfinite(ev.mean_difference_s) &&
               std::fabs(ev.mean_difference_s) > ev.limit_s) {
      ev.consistent = false;
      notes.push_back("mean times differ by " + Fmt(ev.mean_difference_s) + " s, limit " +
                      Fmt(ev.limit_s) + " s");
    } else if (ev.presence[0] == Presence::kNone) {
      notes.push_back("only in the h/2 runs");
    }
    for (const std::string& s : notes) ev.note += (ev.note.empty() ? "" : "; ") + s;
    if (!ev.consistent) out.reasons.push_back("event " + ev.name + ": " + ev.note);
    out.events.push_back(ev);
  }

  // verdicts: each name any run has, and the run's overall "pass"
  std::vector<std::string> vnames;
  for (const EngineRuns* e : eng) {
    for (const RunRecord* r : AllRuns(*e)) {
      if (!r->loaded) continue;
      for (const RunVerdict& v : r->summary.verdicts) {
        if (std::find(vnames.begin(), vnames.end(), v.name) == vnames.end())
          vnames.push_back(v.name);
      }
    }
  }
  vnames.push_back("pass");
  for (const std::string& name : vnames) {
    VerdictResult v;
    v.name = name;
    for (std::size_t i = 0; i < 2; ++i) {
      const EngineRuns& e = *eng[i];
      if (!e.reps.empty()) v.nominal[i] = FindVerdict(e.reps[0], name);
      v.half_step[i] = FindVerdict(e.half, name);
      for (const RunRecord& r : e.reps) {
        const auto p = FindVerdict(r, name);
        if (!p) continue;
        ++v.runs[i];
        if (*p) ++v.passes[i];
      }
    }
    v.agree = v.nominal[0].has_value() && v.nominal[0] == v.nominal[1] &&
              PresenceOf(v.passes[0], v.runs[0]) == PresenceOf(v.passes[1], v.runs[1]);
    if (!v.agree) {
      out.reasons.push_back("verdict " + name + ": nominal " + a.backend + " " +
                            OptBool(v.nominal[0]) + ", " + b.backend + " " + OptBool(v.nominal[1]) +
                            "; passes " + std::to_string(v.passes[0]) + "/" +
                            std::to_string(v.runs[0]) + " vs " + std::to_string(v.passes[1]) + "/" +
                            std::to_string(v.runs[1]));
    }
    out.verdicts.push_back(v);
  }

  // overall
  out.consistent = out.complete && nominal &&
                   std::all_of(out.signals.begin(), out.signals.end(),
                               [](const SignalResult& s) { return s.consistent; }) &&
                   std::all_of(out.events.begin(), out.events.end(),
                               [](const EventResult& e) { return e.consistent; }) &&
                   std::all_of(out.verdicts.begin(), out.verdicts.end(),
                               [](const VerdictResult& v) { return v.agree; });
  return out;
}

}  // namespace halemu::emu::compare
