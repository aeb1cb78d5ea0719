#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""tools/soak's drift rule and --analyze on hand-made series (ctest tools.soak_analysis).

The drift of a phase duration over the cycles is judged by the least-squares slope times the
span and by the difference of the means of the last and first 10 % of cycles, each with 3
standard errors, against 20 ms (docs/reliability.md, "The soak"). Checked here against hand
calculations: a pure trend fails, pure scatter without trend passes however wide its spread,
a step half way fails, a short scattered run is inconclusive, and --analyze rebuilds the
report of an output directory (new with rss.csv, old with only soak-report.json)."""
import importlib.machinery
import importlib.util
import json
import math
import os
import random
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SOAK = os.path.join(HERE, "..", "..", "tools", "soak")
loader = importlib.machinery.SourceFileLoader("soak_tool", SOAK)
spec = importlib.util.spec_from_loader("soak_tool", loader)
soak = importlib.util.module_from_spec(spec)
loader.exec_module(soak)

FRAME = 0.020


def quantised(v):
    """A duration as the bus shows it: a whole number of 20 ms telemetry frames."""
    return round(v / FRAME) * FRAME


class DriftRule(unittest.TestCase):
    def test_a_straight_line_by_hand(self):
        # GIVEN 0.0, 0.1, ..., 0.4 s: slope 0.1 s a cycle over a span of 4, no residual
        d = soak.drift([0.0, 0.1, 0.2, 0.3, 0.4])
        # THEN trend 0.4 s, ends (k = 1) 0.4 s; the scatter is the frame floor 20 ms / sqrt(6)
        # (Sxx = 10): 3 * 0.008165 * 4 / sqrt(10) = 0.03098 s; ends 3 * 0.008165 * sqrt(2)
        self.assertAlmostEqual(d["trend_s"], 0.4, places=12)
        self.assertAlmostEqual(d["ends_s"], 0.4, places=12)
        self.assertAlmostEqual(d["trend_3se_s"], 3 * 0.02 / math.sqrt(6) * 4 / math.sqrt(10), 12)
        self.assertAlmostEqual(d["ends_3se_s"], 3 * 0.02 / math.sqrt(6) * math.sqrt(2), 12)
        self.assertEqual(d["verdict"], "fail")
        # and the spread: min 0, max 0.4, stdev sqrt(0.025) (sample)
        self.assertAlmostEqual(d["spread_s"], 0.4)
        self.assertAlmostEqual(d["stdev_s"], math.sqrt(0.025), places=12)

    def test_a_pure_trend_of_30_ms_over_1000_cycles_fails(self):
        # GIVEN a stand that grows by 30 us a cycle, nothing else
        vals = [5.18 + 30e-6 * i for i in range(1000)]
        d = soak.drift(vals)
        # THEN trend = 30 us * 999 = 29.97 ms, ends = 30 us * 900 = 27 ms (the means of cycles
        # 0-99 and 900-999), each beyond 20 ms + its 3 sigma from the frame floor
        # (3 * 8.16 ms * sqrt(12 / 1000) = 2.7 ms; 3 * 8.16 ms * sqrt(2 / 100) = 3.5 ms)
        self.assertAlmostEqual(d["trend_s"], 30e-6 * 999, places=9)
        self.assertAlmostEqual(d["ends_s"], 30e-6 * 900, places=9)
        self.assertAlmostEqual(d["trend_3se_s"], 3 * 0.02 / math.sqrt(6) * 999 /
                               math.sqrt(1000 * (1000 ** 2 - 1) / 12.0), places=9)
        self.assertEqual(d["verdict"], "fail")

    def test_pure_scatter_without_trend_passes_whatever_its_spread(self):
        # GIVEN the 400-cycle run's stand: 180 ms of scatter of his sit request (gaussian,
        # 40 ms, clipped to +-90 ms), whole frames, no trend, 1000 cycles
        rng = random.Random(9)
        vals = [quantised(5.18 + max(-0.09, min(0.09, rng.gauss(0.0, 0.040))))
                for _ in range(1000)]
        d = soak.drift(vals)
        # THEN the spread is large (the old 50 ms spread rule failed it) but there is no drift:
        # both estimates within 20 ms, resolved (3 sigma: ~40 ms * sqrt(12/1000) * 3 = 13 ms;
        # 40 ms * sqrt(2/100) * 3 = 17 ms)
        self.assertGreaterEqual(d["spread_s"], 0.16 - 1e-9)
        self.assertLess(abs(d["trend_s"]), 0.010)
        self.assertLess(abs(d["ends_s"]), 0.012)
        self.assertLess(d["ends_3se_s"], 0.020)
        self.assertEqual(d["verdict"], "pass")

    def test_a_step_half_way_fails(self):
        # GIVEN a descent 60 ms longer from cycle 500 on (three frames)
        vals = [9.72 + (0.06 if i >= 500 else 0.0) for i in range(1000)]
        d = soak.drift(vals)
        # THEN ends = 60 ms exactly, and the line through the step rises by 90 ms over the
        # span (3/2 of the step; by hand: Sxy = 0.06 * 500 * 250, Sxx = 1000 (1000^2 - 1) / 12,
        # trend = Sxy / Sxx * 999)
        self.assertAlmostEqual(d["ends_s"], 0.06, places=9)
        sxy = 0.06 * 500 * 250.0
        sxx = 1000 * (1000 ** 2 - 1) / 12.0
        self.assertAlmostEqual(d["trend_s"], sxy / sxx * 999, places=9)
        self.assertEqual(d["verdict"], "fail")

    def test_three_cycles_cannot_resolve_20_ms(self):
        # GIVEN the 3-cycle run's descent 9.70, 9.72, 9.74 s: a 40 ms "trend" of 2 frames
        d = soak.drift([9.70, 9.72, 9.74])
        # THEN its 3 sigma from the frame floor alone is 3 * 8.2 ms * 2 / sqrt(2) = 35 ms:
        # neither a pass nor (40 < 20 + 35) a fail
        self.assertAlmostEqual(d["trend_s"], 0.04, places=9)
        self.assertAlmostEqual(d["trend_3se_s"], 3 * 0.02 / math.sqrt(6) * 2 / math.sqrt(2), 9)
        self.assertEqual(d["verdict"], "inconclusive")

    def test_constant_durations_pass_once_the_run_is_long_enough(self):
        # the frame floor alone: 3 * 8.2 ms * sqrt(2 / k) <= 20 ms needs k >= 3, n >= 30
        self.assertEqual(soak.drift([2.0] * 29)["verdict"], "inconclusive")
        self.assertEqual(soak.drift([2.0] * 30)["verdict"], "pass")


def synthetic_summary(n, stand=lambda i: 5.18):
    """A summary.json of n soak cycles: rise 2.9 s, stand, descent 9.72 s, seating 2 s, rest
    7 s (times in whole milliseconds, as halemu writes them)."""
    phases = [{"phase": 0, "t": 0.002}]
    t = 3.762
    for i in range(n):
        for ph, dur in ((1, 2.9), (2, stand(i)), (3, 9.72), (4, 2.0), (0, 7.0)):
            phases.append({"phase": ph, "t": round(t, 3)})
            t += dur
    return {"phases": phases, "sim_time_s": 2.0 + 28.0 * n, "deadline_misses": 0,
            "events": [], "firmware": {"exit_code": 0}, "pass": False,
            "failures": ["verdict com_supported failed"],
            "verdicts": [{"name": "com_supported", "pass": False, "value": 0.016, "limit": 0,
                          "unit": "s"}]}


class Analyze(unittest.TestCase):
    def make_dir(self, n, rss_csv, old_report, stand=lambda i: 5.18):
        d = tempfile.mkdtemp(prefix="soak-analysis-")
        os.makedirs(os.path.join(d, "run"))
        with open(os.path.join(d, "run", "summary.json"), "w") as fh:
            json.dump(synthetic_summary(n, stand), fh)
        open(os.path.join(d, "soak-%d.yaml" % n), "w").close()
        if rss_csv:
            with open(os.path.join(d, "rss.csv"), "w") as fh:
                fh.write("t_wall_s,halemu_kB,hal-firmware_kB,load1\n")
                for i in range(10):
                    fh.write("%.1f,%d,%d,%.2f\n" % (1.0 + 0.5 * i, 38716 + (8 if i == 5 else 0),
                                                    4644, 2.0 + 0.1 * i))
        if old_report:
            with open(os.path.join(d, "soak-report.json"), "w") as fh:
                json.dump({"cycles_requested": n, "wall_time_s": 100.0, "halemu_exit": 1,
                           "rss": {"halemu": {"first_kB": 38716, "last_kB": 38716,
                                              "samples": 5016, "growth_pct": 0.0},
                                   "hal-firmware": {"first_kB": 4644, "last_kB": 4644,
                                                    "samples": 5016, "growth_pct": 0.0}}}, fh)
        return d

    def analyze(self, d):
        out = os.path.join(d, "analysis.json")
        proc = subprocess.run([sys.executable, SOAK, "--analyze", d, "--report", out],
                              capture_output=True, text=True)
        with open(out) as fh:
            return proc.returncode, json.load(fh), proc.stdout

    def test_a_new_directory_with_rss_csv(self):
        # GIVEN 40 clean cycles and 10 RSS samples (one 8 kB bump in the middle)
        d = self.make_dir(40, rss_csv=True, old_report=False)
        rc, r, _ = self.analyze(d)
        # THEN every cycle is found, every phase's drift passes, RSS first / last / max from
        # the samples, the load's mean 2.45 and max 2.9, and the soak passes (exit 0) while
        # the oracle's verdicts are reported as they were
        self.assertEqual(r["cycles_completed"], 40)
        self.assertEqual({k: v["verdict"] for k, v in r["phase_drift"].items()},
                         {k: "pass" for k in soak.PHASE_KEYS})
        self.assertEqual(r["rss"]["halemu"]["first_kB"], 38716)
        self.assertEqual(r["rss"]["halemu"]["max_kB"], 38724)
        self.assertEqual(r["rss"]["hal-firmware"]["samples"], 10)
        self.assertAlmostEqual(r["load1_mean"], 2.45)
        self.assertAlmostEqual(r["load1_max"], 2.9)
        self.assertEqual(r["verdicts"][0]["name"], "com_supported")
        self.assertTrue(r["soak_pass"], r["soak_problems"])
        self.assertEqual(rc, 0)

    def test_an_old_directory_without_rss_csv_and_a_drifting_stand(self):
        # GIVEN the tool's older output (RSS only first / last in soak-report.json) and a
        # stand that lengthens 1 ms a cycle (39 ms over 40 cycles)
        d = self.make_dir(40, rss_csv=False, old_report=True, stand=lambda i: 5.18 + 0.001 * i)
        rc, r, _ = self.analyze(d)
        # THEN RSS comes from the old report, said so in the notes; the stand's drift fails
        # and with it the soak (exit 1); the other phases pass
        self.assertEqual(r["rss"]["halemu"]["last_kB"], 38716)
        self.assertTrue(any("no rss.csv" in n for n in r["notes"]))
        self.assertEqual(r["phase_drift"]["stand_s"]["verdict"], "fail")
        self.assertEqual(r["phase_drift"]["rise_s"]["verdict"], "pass")
        self.assertFalse(r["soak_pass"])
        self.assertIn("stand_s drift fail", r["soak_problems"])
        self.assertEqual(rc, 1)

    def test_a_directory_without_a_summary_is_bad_use(self):
        d = tempfile.mkdtemp(prefix="soak-analysis-")
        proc = subprocess.run([sys.executable, SOAK, "--analyze", d], capture_output=True,
                              text=True)
        self.assertEqual(proc.returncode, 2)
        self.assertIn("no run/summary.json", proc.stderr)


if __name__ == "__main__":
    unittest.main()
