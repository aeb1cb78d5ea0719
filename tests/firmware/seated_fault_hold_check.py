#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Phase 0's safe state in the closed loop (docs/safety.md, "Phase 0's safe state"): a seated
population wearer (tests/firmware/worlds/seated-fault-w004.yaml, the suit's knee spring
giving 41 N m per knee at 90 deg) leans from 2 s to convey that he wants to stand, gets a
fault in phase 0 at 2.5 s while he leans (the therapist's e-stop, and a shoe falling silent)
and must stay seated for the rest of the run, judged on the plant's truth: no fall, no
transfer, no contact other than feet / seat / hands, joints within their stops, his knees never leaving the seated
window (60 deg and more: the spring straightening them is how he slid off the seat), the
seat carrying on average at least 60 % of his weight after the fault, seated at the end, and
the stated reaction (HOLD) performed. The same world with `seated_fault_hold: false` (every
unit off) must break the knee criterion: the check's world does exercise the hazard.

  seated_fault_hold_check.py HALEMU HAL_FIRMWARE WORLD OUT_DIR
"""
import csv
import json
import os
import subprocess
import sys

FAULT_AT_S = 2.5
KNEE_SEATED_MIN_RAD = 1.047  # Params::seated_min_rad (knee, 60 deg)
SEAT_SHARE_MIN = 0.6
G = 9.81


def run(halemu, firmware, world, out, extra):
    cmd = [halemu, "run", world, "--firmware", firmware, "--out", out, "--quiet",
           "--answer-timeout-ms", "20000", "--firmware-arg=--sync-timeout-ms=20000",
           "--firmware-arg=--watchdog-ms=20000", "--stop-grace-ms", "20000"] + extra
    subprocess.run(cmd, check=False)
    with open(os.path.join(out, "summary.json")) as f:
        return json.load(f)


def after_fault(out):
    """min true knee angle, mean seat force, and the reactions stated, from the fault on."""
    knee_min = 10.0
    seat_sum, n = 0.0, 0
    reactions = set()
    with open(os.path.join(out, "trace.csv")) as f:
        r = csv.reader(f)
        h = next(r)
        ix = {name: i for i, name in enumerate(h)}
        for row in r:
            t = float(row[ix["t"]])
            if t < FAULT_AT_S + 0.05:
                continue
            knee_min = min(knee_min, float(row[ix["theta_knee_l_true"]]),
                           float(row[ix["theta_knee_r_true"]]))
            seat_sum += float(row[ix["seat_force"]])
            n += 1
            if row[ix["reaction"]]:
                reactions.add(row[ix["reaction"]])
    return knee_min, seat_sum / max(n, 1), reactions


def verdict(summary, name):
    for v in summary["verdicts"]:
        if v["name"] == name:
            return v["pass"]
    return None


def main():
    halemu, firmware, world, out_dir = sys.argv[1:5]
    os.makedirs(out_dir, exist_ok=True)
    failures = []
    with open(world) as f:
        text = f.read()
    mass_kg = float(text.split("mass_kg: ")[1].split()[0].rstrip(","))
    weight_N = mass_kg * G

    faults = {
        "estop": ["--estop-at", str(FAULT_AT_S)],
        "shoe_dropout": ["--fault", "id=S8,target=shoe_l,at_s=%g" % FAULT_AT_S],
    }
    for label, extra in faults.items():
        out = os.path.join(out_dir, label)
        s = run(halemu, firmware, world, out, extra)
        knee_min, seat_mean, reactions = after_fault(out)
        print("%s: knee min %.3f rad, seat mean %.0f N (%.2f of his weight), reactions %s, "
              "phases %s" % (label, knee_min, seat_mean, seat_mean / weight_N,
                             sorted(reactions), s["phases"]))
        for name in ("no_fall", "joints_within_stops", "no_transfer_started",
                     "hoist_never_loaded", "no_other_contact"):
            if verdict(s, name) is not True:
                failures.append("%s: verdict %s" % (label, name))
        if not any(e["kind"] == "controller_emergency" for e in s["events"]):
            failures.append("%s: no fault shown" % label)
        if knee_min < KNEE_SEATED_MIN_RAD:
            failures.append("%s: a knee left the seated window (%.3f rad)" % (label, knee_min))
        if seat_mean < SEAT_SHARE_MIN * weight_N:
            failures.append("%s: the seat carried %.0f N on average" % (label, seat_mean))
        if not s["oracle"].get("seated_at_end"):
            failures.append("%s: not seated at the end" % label)
        if reactions - {"2"}:
            failures.append("%s: stated reactions %s, not HOLD (2)" % (label, sorted(reactions)))
        if any(e["kind"] == "reaction_not_performed" for e in s["events"]):
            failures.append("%s: reaction_not_performed" % label)

    # the same wearer with every unit off (the reaction before session 11)
    off_world = os.path.join(out_dir, "all-off.yaml")
    with open(off_world, "w") as f:
        f.write(text.replace("  overrides: {", "  overrides: {seated_fault_hold: false, "))
    out = os.path.join(out_dir, "all-off")
    run(halemu, firmware, off_world, out, faults["estop"])
    knee_min, seat_mean, _ = after_fault(out)
    print("all off: knee min %.3f rad, seat mean %.0f N" % (knee_min, seat_mean))
    if knee_min >= KNEE_SEATED_MIN_RAD:
        failures.append("all off: the knees stayed seated (%.3f rad): the world does not "
                        "exercise the spring" % knee_min)

    for f in failures:
        print("FAIL:", f)
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
