#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""bus_down_check.py DIR [--resuming]: the checks of run_bus_down_test.sh on what it left in
DIR (out/ of a `halemu run` over vcan0, vcan0 taken down and up during it; after.log, candump
-L of vcan0 from its return). Without --resuming the controller is hal-firmware, which must
end on the loss and never command again; with it, the stand-in controller told to carry on
(HALEMU_FAKE_RESUME_AFTER_BUS_LOSS): halemu must catch it commanding torque again
(motion_resumed). Exit 1 with the first broken expectation."""
import json
import os
import sys

TORQUE_CMD_IDS = (0x050, 0x051)  # TORQUE_CMD_L, TORQUE_CMD_R (docs/protocol.md)
SYNC_ID = 0x040


def fail(msg):
    sys.exit("bus_down_check: " + msg)


def frames(path):
    """(t_s, id) of each candump -L line."""
    out = []
    with open(path, encoding="utf-8") as fh:
        for line in fh:
            parts = line.split()
            if len(parts) != 3:
                fail("%s: not a candump -L line: %r" % (path, line))
            ident = parts[2].split("#", 1)[0]
            out.append((float(parts[0].strip("()")), int(ident, 16)))
    return out


def main():
    d = sys.argv[1]
    resuming = "--resuming" in sys.argv[2:]
    out = os.path.join(d, "out")
    rc = int(open(os.path.join(d, "halemu.rc")).read())
    if rc != 1:
        fail("halemu exited %d, expected 1 (a failed run)" % rc)
    s = json.load(open(os.path.join(out, "summary.json")))
    if s["pass"]:
        fail("the run passed")
    # halemu reports the loss: the first failure, and a bus_lost event, name the interface down
    failures = s["failures"]
    if not failures or "vcan0" not in failures[0] or "interface down" not in failures[0]:
        fail("the first failure does not name vcan0 down: %r" % failures)
    kinds = [e["kind"] for e in s["events"]]
    ev = {e["kind"]: e for e in s["events"]}
    for kind in ("bus_lost", "bus_back") + (("motion_resumed",) if resuming else
                                            ("controller_lost",)):
        if kind not in ev:
            fail("no %s event: %r" % (kind, kinds))
    if resuming:
        # the stand-in commanded torque again once the bus was back: caught, named, failed
        what = ev["motion_resumed"]["detail"]
        if "motion resumed without a restart" not in what or what not in failures:
            fail("motion_resumed not among the failures as such: %r / %r" % (what, failures))
        if not ev["bus_back"]["t"] <= ev["motion_resumed"]["t"]:
            fail("motion_resumed before bus_back")
        log = frames(os.path.join(out, "can.log"))
        if not any(i in TORQUE_CMD_IDS and t > ev["bus_back"]["t"] for t, i in log):
            fail("no torque command in can.log after the bus came back")
        print("bus_down_check: caught: %s" % what)
        return
    if "motion_resumed" in ev:
        fail("motion resumed: %s" % ev["motion_resumed"]["detail"])
    if not ev["bus_lost"]["t"] <= ev["bus_back"]["t"]:
        fail("bus_back before bus_lost")
    # the firmware reports it too: its bus-error exit, naming the interface down
    fw = s["firmware"]
    tail = fw["stderr_tail"]
    if fw["exit_code"] != 3 or "bus error" not in tail or "Network is down" not in tail:
        fail("the firmware did not end on the bus error (exit %r): %s" % (fw["exit_code"], tail))
    if not any("the firmware ended during the run" in f for f in failures):
        fail("the firmware's end is not among the failures: %r" % failures)
    # the world went on after the loss: up to 3 s after the bus came back, recorded
    if s["sim_time_s"] < ev["bus_back"]["t"] + 2.9:
        fail("the run ended at %.3f s, before 3 s after bus_back (%.3f s)"
             % (s["sim_time_s"], ev["bus_back"]["t"]))
    # outputs complete: no .part, the trace ends with a line per period
    for name in os.listdir(out):
        if name.endswith(".part"):
            fail("left behind: " + name)
    trace = open(os.path.join(out, "trace.csv"), encoding="utf-8").read()
    if not trace.endswith("\n") or trace.count("\n") - 1 != s["periods"]:
        fail("trace.csv has %d rows for %d periods" % (trace.count("\n") - 1, s["periods"]))
    # no torque command on the bus once it is back: in halemu's can.log (simulated time; what
    # the firmware sent just before the loss may be read, and logged, just after it) ...
    log = frames(os.path.join(out, "can.log"))
    late = [t for t, i in log if i in TORQUE_CMD_IDS and t > ev["bus_back"]["t"]]
    if late:
        fail("%d torque commands in can.log after the bus came back, first at %.6f s"
             % (len(late), late[0]))
    if not any(i == SYNC_ID and t > ev["bus_back"]["t"] for t, i in log):
        fail("no SYNC in can.log after the bus came back")
    # ... and on vcan0 itself once it was back (candump): halemu's SYNC, nobody commanding
    after = frames(os.path.join(d, "after.log"))
    if not any(i == SYNC_ID for _, i in after):
        fail("candump saw no SYNC after the bus came back")
    cmds = [i for _, i in after if i in TORQUE_CMD_IDS]
    if cmds:
        fail("candump saw %d torque commands after the bus came back" % len(cmds))
    print("bus_down_check: lost at %.3f s, back at %.3f s, run to %.3f s; firmware exit 3; "
          "%d frames on vcan0 after its return, no torque command"
          % (ev["bus_lost"]["t"], ev["bus_back"]["t"], s["sim_time_s"], len(after)))
    print("bus_down_check: halemu: %s" % failures[0])
    print("bus_down_check: hal-firmware: %s" % tail.strip().splitlines()[-1])


if __name__ == "__main__":
    main()
