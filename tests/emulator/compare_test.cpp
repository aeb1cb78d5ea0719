// SPDX-License-Identifier: MIT
// The arithmetic of `halemu compare` against hand-computed cases on synthetic traces and
// summaries: RMS / max on the scenario clock, event distributions and limits, the dt/2
// floor, verdict agreement, completeness; and the strict reading of tolerance files,
// traces and summaries (bad input names file, line, key and range).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <sstream>
#include <string>

#include "halemu/emu/compare/comparison.hpp"
#include "halemu/emu/compare/referee.hpp"

namespace halemu::emu::compare {
namespace {

constexpr double kRadPerDeg = M_PI / 180.0;

Trace T(const std::string& csv) {
  std::istringstream in(csv);
  return ParseTrace(in, "synthetic.csv");
}

/// A summary.json with the given verdict / phase / event items.
std::string SummaryJson(bool pass, const std::string& verdicts, const std::string& phases,
                        const std::string& events, double sim_time_s = 1.0) {
  return std::string("{\"backend\": \"bullet\", \"seed\": 1, \"duration_s\": 1, \"sim_time_s\": ") +
         std::to_string(sim_time_s) +
         ", \"wall_time_s\": 0.5, \"interrupted\": false, \"pass\": " + (pass ? "true" : "false") +
         ", \"verdicts\": [" + verdicts + "], \"phases\": [" + phases + "], \"events\": [" +
         events + "], \"failures\": [], \"command_line\": \"halemu run x\"}";
}

RunRecord MakeRun(const std::string& id, const std::string& csv, const std::string& summary) {
  RunRecord r;
  r.id = id;
  r.trace = T(csv);
  r.summary = ParseSummary(summary, id + "/summary.json");
  r.loaded = true;
  return r;
}

Tolerances Loose() {
  Tolerances tol;
  for (const QuantitySpec& q : Quantities()) tol.signals[q.name] = {1e9, 1e9};
  tol.event_time_s = 0.1;
  tol.floor_factor = 2.0;
  tol.spread_sigmas = 2.0;
  return tol;
}

/// A trace with every compared column: x in theta_hip_l_true, 0 elsewhere.
std::string FullTrace(const std::vector<std::pair<double, double>>& rows) {
  std::string header = "t";
  for (const SignalSpec& s : ComparedSignals()) header += "," + s.column;
  std::string csv = header + "\n";
  for (const auto& [t, x] : rows) {
    csv += std::to_string(t);
    for (const SignalSpec& s : ComparedSignals()) {
      csv += "," + (s.column == "theta_hip_l_true" ? std::to_string(x) : std::string("0"));
    }
    csv += "\n";
  }
  return csv;
}

// ---- signals ----

TEST(CompareColumn, RmsAndMaxOverTheCommonClockByHand) {
  // GIVEN a: t 1..4 ms = 0, 1, 2, 3; b: t 2..5 ms = 1, 1, 5, 9 (b starts 1 ms later)
  const Trace a = T("t,x\n0.001,0\n0.002,1\n0.003,2\n0.004,3\n");
  const Trace b = T("t,x\n0.002,1\n0.003,1\n0.004,5\n0.005,9\n");
  // WHEN compared on the scenario clock
  const Difference d = CompareColumn(a, b, "x");
  // THEN only t = 2, 3, 4 ms count: differences 0, 1, -2 -> RMS sqrt(5/3), max 2 at 4 ms
  EXPECT_EQ(d.common_rows, 3u);
  EXPECT_EQ(d.samples, 3u);
  EXPECT_NEAR(d.rms, std::sqrt(5.0 / 3.0), 1e-12);
  EXPECT_DOUBLE_EQ(d.max, 2.0);
  EXPECT_NEAR(d.t_max_s, 0.004, 1e-12);
  EXPECT_NEAR(d.t_begin_s, 0.002, 1e-12);
  EXPECT_NEAR(d.t_end_s, 0.004, 1e-12);
}

TEST(CompareColumn, EmptyFieldsAreLeftOutAndCounted) {
  // COP is empty while the feet are unloaded: a row with one empty field is not a difference
  const Trace a = T("t,x\n0.001,\n0.002,4\n0.003,\n");
  const Trace b = T("t,x\n0.001,\n0.002,1\n0.003,7\n");
  const Difference d = CompareColumn(a, b, "x");
  EXPECT_EQ(d.samples, 1u);
  EXPECT_EQ(d.defined_in_one, 1u);
  EXPECT_DOUBLE_EQ(d.rms, 3.0);
  EXPECT_DOUBLE_EQ(d.max, 3.0);
}

TEST(CompareColumn, FirstExceedanceIsWhereTheRunsPart) {
  // differences 0, 1, -2, 3 at 2..5 ms: first beyond 1.5 at 4 ms, beyond 5 never
  const Trace a = T("t,x\n0.002,1\n0.003,2\n0.004,3\n0.005,9\n");
  const Trace b = T("t,x\n0.002,1\n0.003,1\n0.004,5\n0.005,6\n");
  EXPECT_NEAR(FirstExceedance(a, b, "x", 1.5), 0.004, 1e-12);
  EXPECT_NEAR(FirstExceedance(a, b, "x", 0.5), 0.003, 1e-12);
  EXPECT_TRUE(std::isnan(FirstExceedance(a, b, "x", 5.0)));
}

TEST(CompareColumn, AMissingColumnIsAnError) {
  const Trace a = T("t,x\n0.001,1\n");
  const Trace b = T("t,y\n0.001,1\n");
  EXPECT_THROW(CompareColumn(a, b, "x"), CompareError);
}

// ---- statistics ----

TEST(Distribute, MeanSampleStdAndMedianByHand) {
  // {1, 2, 4} present, one absent: mean 7/3, sample variance ((4/3)^2 + (1/3)^2 + (5/3)^2) / 2
  const Distribution d = Distribute({1.0, kNaN, 4.0, 2.0});
  EXPECT_EQ(d.runs, 4u);
  EXPECT_EQ(d.present, 3u);
  EXPECT_NEAR(d.mean, 7.0 / 3.0, 1e-12);
  EXPECT_NEAR(d.std, std::sqrt((16.0 + 1.0 + 25.0) / 9.0 / 2.0), 1e-12);
  EXPECT_DOUBLE_EQ(d.median, 2.0);
  EXPECT_DOUBLE_EQ(d.min, 1.0);
  EXPECT_DOUBLE_EQ(d.max, 4.0);
  // an even count: the median is the mean of the middle two; one sample has no std
  EXPECT_DOUBLE_EQ(Distribute({3.0, 1.0, 2.0, 10.0}).median, 2.5);
  EXPECT_TRUE(std::isnan(Distribute({3.0}).std));
}

TEST(Presence, AllSomeNone) {
  EXPECT_EQ(PresenceOf(0, 3), Presence::kNone);
  EXPECT_EQ(PresenceOf(2, 3), Presence::kSome);
  EXPECT_EQ(PresenceOf(3, 3), Presence::kAll);
}

// ---- events ----

TEST(NameEvents, PhaseEntriesAfterTheFirstAndOccurrencesNumbered) {
  const auto ev = NameEvents({{0, 0.002}, {1, 3.0}, {2, 6.0}, {1, 9.0}},
                             {{"seat_off", 4.0}, {"seated", 20.0}, {"seat_off", 25.0}});
  ASSERT_EQ(ev.size(), 6u);
  EXPECT_EQ(ev[0].name, "phase_1");
  EXPECT_EQ(ev[1].name, "phase_2");
  EXPECT_EQ(ev[2].name, "phase_1#2");
  EXPECT_DOUBLE_EQ(ev[2].t_s, 9.0);
  EXPECT_EQ(ev[3].name, "seat_off");
  EXPECT_EQ(ev[5].name, "seat_off#2");
}

/// Two engines whose seat-off happens at the given times (reps[0] = nominal), at h/2 at
/// the given time.
EngineRuns SeatOffRuns(const std::string& backend, const std::vector<double>& times, double half) {
  EngineRuns e;
  e.backend = backend;
  const std::string csv = FullTrace({{0.001, 0.0}, {0.002, 0.0}});
  for (std::size_t k = 0; k < times.size(); ++k) {
    const std::string ev =
        "{\"t\": " + std::to_string(times[k]) + ", \"kind\": \"seat_off\", \"detail\": \"\"}";
    e.reps.push_back(
        MakeRun(backend + "-" + std::to_string(k), csv, SummaryJson(true, "", "", ev)));
  }
  const std::string ev = "{\"t\": " + std::to_string(half) + ", \"kind\": \"seat_off\"}";
  e.half = MakeRun(backend + "-half", csv, SummaryJson(true, "", "", ev));
  return e;
}

TEST(CompareEvents, MeanDifferenceAgainstToleranceFloorAndStandardErrorByHand) {
  // GIVEN seat-off at 1.0/1.1/1.2 s on one engine, 1.3/1.4/1.5 s on the other (sd 0.1 each),
  // h/2 runs 0.02 s and 0.01 s from the nominal ones
  const EngineRuns a = SeatOffRuns("bullet", {1.0, 1.1, 1.2}, 1.02);
  const EngineRuns b = SeatOffRuns("ode", {1.3, 1.4, 1.5}, 1.31);
  Tolerances tol = Loose();
  // WHEN compared with a 0.1 s tolerance
  const Comparison c = Compare(a, b, tol);
  ASSERT_EQ(c.events.size(), 1u);
  const EventResult& e = c.events[0];
  // THEN mean diff -0.3 s; SE sqrt(0.01/3 + 0.01/3); floor 2 (0.02 + 0.01) = 0.06 < 0.1;
  // limit 0.1 + 2 SE = 0.263 s < 0.3 s: inconsistent
  const double se = std::sqrt(0.01 / 3.0 + 0.01 / 3.0);
  EXPECT_NEAR(e.mean_difference_s, -0.3, 1e-9);
  EXPECT_NEAR(e.nominal_difference_s, -0.3, 1e-9);
  EXPECT_NEAR(e.standard_error_s, se, 1e-9);
  EXPECT_NEAR(e.floor_s, 0.06, 1e-9);
  EXPECT_NEAR(e.limit_s, 0.1 + 2.0 * se, 1e-9);
  EXPECT_FALSE(e.consistent);
  EXPECT_FALSE(c.consistent);
  // a 0.2 s tolerance: limit 0.363 s, consistent
  tol.event_time_s = 0.2;
  const Comparison c2 = Compare(a, b, tol);
  EXPECT_TRUE(c2.events[0].consistent);
  EXPECT_TRUE(c2.consistent) << (c2.reasons.empty() ? "" : c2.reasons[0]);
  // a floor above the tolerance takes its place: h/2 0.2 s off on one engine -> floor 0.42
  const EngineRuns b_slow = SeatOffRuns("ode", {1.3, 1.4, 1.5}, 1.5);
  tol.event_time_s = 0.1;
  const Comparison c3 = Compare(a, b_slow, tol);  // (a reference into a temporary dangles)
  const EventResult& e3 = c3.events[0];
  EXPECT_NEAR(e3.floor_s, 2.0 * (0.02 + 0.2), 1e-9);
  EXPECT_NEAR(e3.limit_s, 0.44 + 2.0 * se, 1e-9);
  EXPECT_TRUE(e3.consistent);
}

TEST(CompareEvents, AnEventOnOneEngineOnlyIsInconsistent) {
  EngineRuns a = SeatOffRuns("bullet", {1.0, 1.0}, 1.0);
  EngineRuns b = SeatOffRuns("ode", {1.0, 1.0}, 1.0);
  // ode never leaves the seat
  for (RunRecord& r : b.reps) r.summary.events.clear();
  b.half.summary.events.clear();
  const Comparison c = Compare(a, b, Loose());
  ASSERT_EQ(c.events.size(), 1u);
  EXPECT_EQ(c.events[0].presence[0], Presence::kAll);
  EXPECT_EQ(c.events[0].presence[1], Presence::kNone);
  EXPECT_FALSE(c.events[0].consistent);
  EXPECT_FALSE(c.consistent);
}

// ---- signals with the floor ----

TEST(CompareSignals, AboveTheToleranceButBelowTheStepErrorFloorCounts) {
  // GIVEN nominal hip angles 0.10 rad apart at one of two rows -> RMS 0.1/sqrt(2), max 0.1;
  // each engine's h/2 run 0.03 rad off at that row -> floor max 2 (0.03 + 0.03) = 0.12
  EngineRuns a, b;
  a.backend = "bullet";
  b.backend = "ode";
  const std::string s = SummaryJson(true, "", "", "");
  a.reps.push_back(MakeRun("bullet-0", FullTrace({{0.001, 0.0}, {0.002, 0.10}}), s));
  a.half = MakeRun("bullet-half", FullTrace({{0.001, 0.0}, {0.002, 0.13}}), s);
  b.reps.push_back(MakeRun("ode-0", FullTrace({{0.001, 0.0}, {0.002, 0.0}}), s));
  b.half = MakeRun("ode-half", FullTrace({{0.001, 0.0}, {0.002, 0.03}}), s);
  Tolerances tol = Loose();
  tol.signals["joint_angle"] = {0.05, 0.08};
  // WHEN compared
  const Comparison c = Compare(a, b, tol);
  const SignalResult* hip = nullptr;
  for (const SignalResult& r : c.signals) {
    if (r.spec.column == "theta_hip_l_true") hip = &r;
  }
  ASSERT_NE(hip, nullptr);
  // THEN the difference exceeds the stated tolerance but not the floor
  EXPECT_NEAR(hip->nominal.rms, 0.1 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(hip->nominal.max, 0.1, 1e-9);
  EXPECT_NEAR(hip->convergence[0].max, 0.03, 1e-9);
  EXPECT_NEAR(hip->floor.max, 0.12, 1e-9);
  EXPECT_NEAR(hip->floor.rms, 2.0 * 2.0 * 0.03 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(hip->limit.max, 0.12, 1e-9);
  EXPECT_EQ(hip->within, "floor");
  EXPECT_TRUE(hip->consistent);
  EXPECT_TRUE(c.consistent);
  // with converged engines (h/2 = h) the same difference exceeds the limit
  a.half = MakeRun("bullet-half", FullTrace({{0.001, 0.0}, {0.002, 0.10}}), s);
  b.half = MakeRun("ode-half", FullTrace({{0.001, 0.0}, {0.002, 0.0}}), s);
  const Comparison c2 = Compare(a, b, tol);
  for (const SignalResult& r : c2.signals) {
    if (r.spec.column == "theta_hip_l_true") {
      EXPECT_EQ(r.within, "exceeds");
      EXPECT_FALSE(r.consistent);
    }
  }
  EXPECT_FALSE(c2.consistent);
}

TEST(CompareSignals, ANominalPairAboveTheLimitCountsWhenTheMedianPairIsWithin) {
  // GIVEN converged engines (h/2 = h: no floor) and a hip tolerance of 0.05 RMS / 0.08 max;
  // the nominal pair 0.10 rad apart at one of two rows (RMS 0.0707, max 0.10: above it)
  EngineRuns a, b;
  a.backend = "bullet";
  b.backend = "ode";
  const std::string s = SummaryJson(true, "", "", "");
  const auto trace = [](double x) { return FullTrace({{0.001, 0.0}, {0.002, x}}); };
  a.reps.push_back(MakeRun("bullet-0", trace(0.10), s));
  b.reps.push_back(MakeRun("ode-0", trace(0.0), s));
  a.half = MakeRun("bullet-half", trace(0.10), s);
  b.half = MakeRun("ode-half", trace(0.0), s);
  // and two perturbed pairs 0.02 and 0.04 rad apart (both within the tolerance)
  a.reps.push_back(MakeRun("bullet-1", trace(0.02), s));
  b.reps.push_back(MakeRun("ode-1", trace(0.0), s));
  a.reps.push_back(MakeRun("bullet-2", trace(0.04), s));
  b.reps.push_back(MakeRun("ode-2", trace(0.0), s));
  Tolerances tol = Loose();
  tol.signals["joint_angle"] = {0.05, 0.08};
  const auto hip = [](const Comparison& c) {
    for (const SignalResult& r : c.signals) {
      if (r.spec.column == "theta_hip_l_true") return r;
    }
    return SignalResult{};
  };
  // WHEN compared THEN the median pair (RMS 0.04 / sqrt 2, max 0.04) is within: "spread"
  const SignalResult r = hip(Compare(a, b, tol));
  EXPECT_NEAR(r.nominal.max, 0.10, 1e-9);
  EXPECT_NEAR(r.pair_median.rms, 0.04 / std::sqrt(2.0), 1e-9);
  EXPECT_NEAR(r.pair_median.max, 0.04, 1e-9);
  EXPECT_EQ(r.within, "spread");
  EXPECT_TRUE(r.consistent);
  // WHEN a second pair is as far apart as the nominal one THEN the median is too: "exceeds"
  a.reps[2] = MakeRun("bullet-2", trace(0.10), s);
  const SignalResult r2 = hip(Compare(a, b, tol));
  EXPECT_NEAR(r2.pair_median.max, 0.10, 1e-9);
  EXPECT_EQ(r2.within, "exceeds");
  EXPECT_FALSE(r2.consistent);
  // WHEN only one perturbed pair exists (2 pairs) THEN there is no median and the nominal
  // pair decides alone
  a.reps.pop_back();
  b.reps.pop_back();
  const SignalResult r3 = hip(Compare(a, b, tol));
  EXPECT_TRUE(std::isnan(r3.pair_median.rms));
  EXPECT_EQ(r3.within, "exceeds");
}

// ---- verdicts and completeness ----

EngineRuns VerdictRuns(const std::string& backend, const std::vector<bool>& standing_passes) {
  EngineRuns e;
  e.backend = backend;
  const std::string csv = FullTrace({{0.001, 0.0}});
  for (std::size_t k = 0; k < standing_passes.size(); ++k) {
    const bool p = standing_passes[k];
    const std::string v = std::string("{\"name\": \"standing_reached_by_s\", \"pass\": ") +
                          (p ? "true" : "false") + ", \"value\": null, \"limit\": 10}";
    e.reps.push_back(MakeRun(backend + "-" + std::to_string(k), csv, SummaryJson(p, v, "", "")));
  }
  e.half = e.reps[0];
  e.half.id = backend + "-half";
  return e;
}

const VerdictResult& Find(const Comparison& c, const std::string& name) {
  for (const VerdictResult& v : c.verdicts) {
    if (v.name == name) return v;
  }
  static const VerdictResult kNone;
  return kNone;
}

TEST(CompareVerdicts, AgreementNeedsTheSameNominalOutcomeAndTheSameAllSomeNone) {
  // both fail everywhere: they agree (a failing scenario compares like a passing one)
  EXPECT_TRUE(Find(Compare(VerdictRuns("bullet", {false, false}),
                           VerdictRuns("ode", {false, false}), Loose()),
                   "standing_reached_by_s")
                  .agree);
  // nominal pass on both, but one perturbed repetition fails on ode only: disagree
  const Comparison c = Compare(VerdictRuns("bullet", {true, true, true}),
                               VerdictRuns("ode", {true, false, true}), Loose());
  const VerdictResult& v = Find(c, "standing_reached_by_s");
  EXPECT_EQ(v.passes[0], 3u);
  EXPECT_EQ(v.passes[1], 2u);
  EXPECT_EQ(v.runs[1], 3u);
  EXPECT_FALSE(v.agree);
  EXPECT_FALSE(Find(c, "pass").agree);
  EXPECT_FALSE(c.consistent);
  // marginal on both (some repetitions fail on each): agree
  EXPECT_TRUE(Find(Compare(VerdictRuns("bullet", {true, false, true}),
                           VerdictRuns("ode", {true, true, false}), Loose()),
                   "standing_reached_by_s")
                  .agree);
  // different nominal outcomes: disagree
  EXPECT_FALSE(Find(Compare(VerdictRuns("bullet", {true, false}), VerdictRuns("ode", {false, true}),
                            Loose()),
                    "standing_reached_by_s")
                   .agree);
}

TEST(CompareCompleteness, AMissingOrShortRunMakesTheComparisonIncomplete) {
  EngineRuns a = VerdictRuns("bullet", {true, true});
  EngineRuns b = VerdictRuns("ode", {true, true});
  EXPECT_TRUE(Compare(a, b, Loose()).complete);
  EXPECT_STREQ(ResultName(Compare(a, b, Loose())), "consistent");
  // a run that produced nothing
  b.reps[1].loaded = false;
  b.reps[1].error = "no summary.json";
  Comparison c = Compare(a, b, Loose());
  EXPECT_FALSE(c.complete);
  EXPECT_FALSE(c.consistent);
  EXPECT_STREQ(ResultName(c), "incomplete");
  // a run cut short (its firmware died at 0.5 s of 1 s)
  b = VerdictRuns("ode", {true, true});
  b.half.summary.sim_time_s = 0.5;
  c = Compare(a, b, Loose());
  EXPECT_FALSE(c.complete);
  ASSERT_FALSE(c.reasons.empty());
  EXPECT_NE(c.reasons[0].find("ode-half stopped at t = 0.5"), std::string::npos);
}

// ---- tolerance files ----

constexpr char kCompleteTolerances[] =
    "floor_factor: 2\n"
    "spread_sigmas: 1.5\n"
    "events: {time_s: 0.05}\n"
    "signals:\n"
    "  joint_angle_deg: {rms: 1.0, max: 3.0}\n"
    "  torque_Nm: {rms: 2, max: 10}\n"
    "  cop_m: {rms: 0.01, max: 0.03}\n"
    "  pad_force_N: {rms: 15, max: 80}\n"
    "  seat_force_N: {rms: 15, max: 80}\n"
    "  trunk_angle_deg: {rms: 2, max: 4}\n"
    "  com_m: {rms: 0.005, max: 0.015}\n";

TEST(Tolerances, DegreesInTheFileRadiansInside) {
  Tolerances tol;
  ApplyTolerances(kCompleteTolerances, "t.yaml", true, &tol);
  EXPECT_NEAR(tol.signals["joint_angle"].rms, 1.0 * kRadPerDeg, 1e-15);
  EXPECT_NEAR(tol.signals["trunk_angle"].max, 4.0 * kRadPerDeg, 1e-15);
  EXPECT_DOUBLE_EQ(tol.signals["pad_force"].max, 80.0);
  EXPECT_DOUBLE_EQ(tol.event_time_s, 0.05);
  EXPECT_DOUBLE_EQ(tol.spread_sigmas, 1.5);
  EXPECT_EQ(tol.origin["joint_angle.rms"], "t.yaml:5");
  // an override changes only what it names
  ApplyTolerances("signals: {cop_m: {max: 0.05}}\n", "o.yaml", false, &tol);
  EXPECT_DOUBLE_EQ(tol.signals["cop"].max, 0.05);
  EXPECT_DOUBLE_EQ(tol.signals["cop"].rms, 0.01);
  EXPECT_EQ(tol.origin["cop.max"], "o.yaml:1");
}

TEST(Tolerances, TheDefaultFileIsComplete) {
  Tolerances tol;
  ASSERT_NO_THROW(ApplyTolerancesFile(HALEMU_WORLDS_DIR "/compare/tolerances.yaml", true, &tol));
  for (const QuantitySpec& q : Quantities()) {
    EXPECT_GT(tol.signals[q.name].rms, 0.0) << q.name;
    EXPECT_GE(tol.signals[q.name].max, tol.signals[q.name].rms) << q.name;
  }
}

std::string ErrorOf(const std::string& text, bool complete) {
  Tolerances tol;
  try {
    ApplyTolerances(text, "bad.yaml", complete, &tol);
  } catch (const CompareError& e) {
    return e.what();
  }
  return "";
}

TEST(Tolerances, BadInputNamesFileLineKeyAndRange) {
  EXPECT_EQ(ErrorOf("signals: {joint_angle_deg: {rms: -1}}\n", false),
            "bad.yaml:1:34: signals.joint_angle_deg.rms: -1 out of range [0, 90] deg");
  EXPECT_EQ(ErrorOf("signals:\n  pad_force_N: {rms: lots}\n", false),
            "bad.yaml:2:22: signals.pad_force_N.rms: expected a number in [0, 5000] N");
  EXPECT_NE(ErrorOf("signals: {knee_deg: {rms: 1}}\n", false)
                .find("bad.yaml:1:11: signals.knee_deg: unknown key (allowed: com_m, cop_m"),
            std::string::npos);
  EXPECT_NE(ErrorOf("floor_factor: 2\n", true).find("spread_sigmas: missing"), std::string::npos);
  EXPECT_NE(ErrorOf("events: [1, 2]\n", false).find("bad.yaml:1:9: events: expected a map"),
            std::string::npos);
  EXPECT_NE(ErrorOf("events: {time_s: 1\n", false).find("YAML syntax error"), std::string::npos);
}

// ---- traces and summaries ----

std::string TraceError(const std::string& csv) {
  try {
    T(csv);
  } catch (const CompareError& e) {
    return e.what();
  }
  return "";
}

TEST(ReadBack, BadTracesNameTheLineAndColumn) {
  EXPECT_EQ(TraceError("x,t\n1,2\n"), "synthetic.csv:1: the first column must be 't', got 'x'");
  EXPECT_EQ(TraceError("t,x\n0.001,abc\n"), "synthetic.csv:2: column 'x': not a number");
  EXPECT_EQ(TraceError("t,x\n0.001,1\n0.002\n"), "synthetic.csv:3: 1 fields, the header has 2");
  EXPECT_EQ(TraceError("t,x\n0.002,1\n0.001,1\n"),
            "synthetic.csv:3: column 't': must increase from row to row");
  EXPECT_EQ(TraceError(""), "synthetic.csv:1: empty trace (expected the header line)");
}

TEST(ReadBack, SummaryFieldsAndMissingKeys) {
  const RunSummary s = ParseSummary(
      SummaryJson(false, "{\"name\": \"no_fall\", \"pass\": true, \"value\": 0}",
                  "{\"phase\": 0, \"t\": 0.003}, {\"phase\": 1, \"t\": 3.5}",
                  "{\"t\": 4.1, \"kind\": \"seat_off\", \"detail\": \"a \\\"b\\\"\"}", 0.7),
      "s.json");
  EXPECT_FALSE(s.pass);
  EXPECT_FALSE(s.Complete());  // 0.7 s of 1 s
  ASSERT_EQ(s.verdicts.size(), 1u);
  EXPECT_TRUE(s.verdicts[0].pass);
  ASSERT_EQ(s.events.size(), 2u);
  EXPECT_EQ(s.events[0].name, "phase_1");
  EXPECT_DOUBLE_EQ(s.events[1].t_s, 4.1);
  try {
    ParseSummary("{\"backend\": \"ode\"}", "s.json");
    FAIL() << "no error";
  } catch (const CompareError& e) {
    EXPECT_STREQ(e.what(), "s.json: seed: missing");
  }
  EXPECT_THROW(ParseSummary("[1, 2]", "s.json"), CompareError);
}

}  // namespace
}  // namespace halemu::emu::compare

namespace halemu::emu::compare {
namespace {

// The referee of three engines, pair order (0,1), (0,2), (1,2), against every case by hand.
const std::array<std::string, 3> kThree{"bullet", "ode", "mujoco"};
constexpr std::array<bool, 3> kAllComplete{true, true, true};

TEST(CompareReferee, AllPairsAgreeIsConsistent) {
  const RefereeDecision d = Referee(kThree, {true, true, true}, kAllComplete);
  EXPECT_EQ(d.result, "consistent");
  EXPECT_EQ(d.outlier, -1);
  EXPECT_EQ(RefereeExitCode(d), 0);
}

TEST(CompareReferee, TheThirdSidesWithOneOfADisagreeingPair) {
  // GIVEN bullet and ode disagree, mujoco agrees with bullet only THEN ode is outvoted and
  // mujoco is named as the referee that decided
  RefereeDecision d = Referee(kThree, {false, true, false}, kAllComplete);
  EXPECT_EQ(d.result, "decided");
  EXPECT_EQ(d.outlier, 1);
  EXPECT_EQ(d.referee, 2);
  EXPECT_NE(d.explanation.find("sided with bullet"), std::string::npos) << d.explanation;
  EXPECT_EQ(RefereeExitCode(d), 0);
  // and with ode only: bullet is outvoted
  d = Referee(kThree, {false, false, true}, kAllComplete);
  EXPECT_EQ(d.result, "decided");
  EXPECT_EQ(d.outlier, 0);
  EXPECT_NE(d.explanation.find("sided with ode"), std::string::npos) << d.explanation;
}

TEST(CompareReferee, AThirdEngineDisagreeingWithAnAgreeingPairIsTheOutlier) {
  const RefereeDecision d = Referee(kThree, {true, false, false}, kAllComplete);
  EXPECT_EQ(d.result, "decided");
  EXPECT_EQ(d.outlier, 2);
  EXPECT_EQ(d.referee, -1);  // the primary pair agreed: nothing to referee
  EXPECT_NE(d.explanation.find("mujoco is the outlier"), std::string::npos) << d.explanation;
}

TEST(CompareReferee, ARefereeAgreeingWithBothCannotDecide) {
  const RefereeDecision d = Referee(kThree, {false, true, true}, kAllComplete);
  EXPECT_EQ(d.result, "undecided");
  EXPECT_EQ(d.referee, 2);
  EXPECT_EQ(d.outlier, -1);
  EXPECT_EQ(RefereeExitCode(d), 1);
}

TEST(CompareReferee, NoTwoAgreeingOrAMissingRunDecidesNothing) {
  EXPECT_EQ(Referee(kThree, {false, false, false}, kAllComplete).result, "inconsistent");
  const RefereeDecision d = Referee(kThree, {true, true, true}, {true, false, true});
  EXPECT_EQ(d.result, "incomplete");
  EXPECT_EQ(RefereeExitCode(d), 1);
}

}  // namespace
}  // namespace halemu::emu::compare
