#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Phase 0's figures over a population's runs (docs/closed-loop-status.md, session 11): how
many wearers sat through phase 0 until their rise (or the end), the first fault the firmware
showed before phase 1 by its bits, and what became of the wearers with such a fault (a fall
or a contact other than feet / seat / hands after it, seated at the end). Read from each
run's summary.json (phases, events, oracle); the rises themselves: population_figures.py
(branch s11-rise).

  halemu population worlds/populations/clinical.yaml --n 50 --jobs 2 --out /tmp/pop
  /usr/bin/python3 tests/firmware/core/phase0_figures.py /tmp/pop
"""
import collections
import glob
import json
import os
import sys

SELF_TEST_S = 0.5  # Params::self_test_us
BAD = ("other_contact", "joint_past_stop")
# the supervisor's fault bits (docs/safety.md, "Faults")
BIT_NAMES = {
    0: "estop", 1: "unit_timeout", 2: "unit_reported", 3: "pot_range", 4: "pot_jump",
    5: "joint_speed", 6: "torque_tracking", 7: "overcurrent", 8: "shoe_timeout",
    9: "frf_range", 10: "frf_plausibility", 11: "accel_timeout", 12: "accel_magnitude",
    13: "trunk_consistency", 14: "comm_integrity", 15: "asymmetry", 16: "tracking_error",
    17: "deadline", 18: "self_test", 19: "params", 20: "descent_overrun",
    21: "transfer_timeout", 22: "chain_consistency", 23: "pot_stuck", 24: "link_lost",
    25: "partial_torque",
}


def bits_of(event):
    """The fault bits of a controller_emergency event ("fault_bits 0x00000020")."""
    return int(event["detail"].split()[-1], 16)


def names(bits):
    return "+".join(BIT_NAMES.get(b, str(b)) for b in range(32) if bits >> b & 1) or "-"


def main():
    root = sys.argv[1]
    stat = collections.Counter()
    first_fault = collections.Counter()
    examples = collections.defaultdict(list)
    for path in sorted(glob.glob(os.path.join(root, "runs", "w*", "summary.json"))):
        wearer = os.path.basename(os.path.dirname(path))
        with open(path) as f:
            s = json.load(f)
        stat["runs"] += 1
        stat["passed"] += bool(s["pass"])
        first = {}
        for p in s["phases"]:
            first.setdefault(p["phase"], p["t"])
        end_s = s.get("sim_time_s") or s["duration_s"]
        phase1_s = first.get(1, end_s)
        events = s["events"]
        faults = [e for e in events if e["kind"] == "controller_emergency"]
        bad = [e for e in events if e["kind"].startswith("fall") or e["kind"] in BAD]
        seated_fault = [e for e in faults if e["t"] < phase1_s]
        early_bad = [e for e in bad if e["t"] < phase1_s]
        stat["fault before the self-test (%.1f s)" % SELF_TEST_S] += bool(
            seated_fault and seated_fault[0]["t"] < SELF_TEST_S)
        stat["self-test failed (bit 18)"] += any(bits_of(e) >> 18 & 1 for e in seated_fault)
        stat["sat through phase 0 (no fall, no other contact before phase 1 or the end)"] += (
            not early_bad)
        unprompted = [e for e in early_bad if not seated_fault or e["t"] < seated_fault[0]["t"]]
        stat["a fall / other contact / joint past its stop in phase 0 before any fault"] += bool(
            unprompted)
        for k in (1, 2, 3, 4):
            stat["reached phase %d" % k] += k in first
        stat["seated at end"] += bool(s["oracle"].get("seated_at_end"))
        stat["runs with a fall"] += any(e["kind"].startswith("fall") for e in events)
        if seated_fault:
            f0 = seated_fault[0]
            cls = names(bits_of(f0))
            first_fault[cls] += 1
            examples[cls].append("%s@%.2f" % (wearer, f0["t"]))
            stat["a fault in phase 0"] += 1
            after = [e for e in bad if e["t"] >= f0["t"]]
            stat["  ... then a fall / other contact / joint past its stop"] += bool(after)
            stat["  ... seated at the end"] += bool(s["oracle"].get("seated_at_end"))
            stat["  ... then a rise (phase 1)"] += 1 in first
        mismatch = [e for e in events if e["kind"] == "reaction_not_performed"]
        stat["reaction_not_performed"] += bool(mismatch)
    for k, v in stat.items():
        print("%-80s %d" % (k, v))
    print("first fault before phase 1 (bits at its onset):")
    for cls, n in first_fault.most_common():
        print("  %-40s %2d  %s" % (cls, n, " ".join(examples[cls][:6])))


if __name__ == "__main__":
    main()
