#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Checks the C++ codec's table against halemu.dbc, loaded with python3-canmatrix.

usage: dbc_check.py DBC TABLE_DUMP_EXE
Every message and signal must agree: id, DLC, framing under the default bus profile (CAN FD
as canmatrix reads VFrameFormat, bit-rate switch as the CANFD_BRS attribute, the bus type
"CAN FD"), sender, receivers, cycle time, send type,
inhibit time, timer offset (GenMsgStartDelayTime), SYNC ticks, E2E data id; per signal start bit, length, byte order, signedness,
factor, offset, min, max, unit. Exits 1 with one line per difference.
"""
import json
import math
import re
import subprocess
import sys

import canmatrix.formats


def load_dbc(path):
    db = canmatrix.formats.loadp_flat(path)
    if db is None or not db.frames:
        sys.exit(f"dbc_check: {path}: canmatrix loaded no frames")
    return db


def close(a, b):
    return math.isclose(float(a), float(b), rel_tol=1e-6, abs_tol=1e-9)


def main():
    dbc_path, dump_exe = sys.argv[1], sys.argv[2]
    db = load_dbc(dbc_path)
    table = json.loads(subprocess.run([dump_exe], check=True, capture_output=True,
                                      text=True).stdout)["messages"]
    errors = []
    # the bus type from the text: this canmatrix's global-attribute pattern stops at the space
    # in "CAN FD" (cantools and CANdb++ read it)
    with open(dbc_path) as f:
        bus_type = re.findall(r'^BA_ "BusType" "([^"]*)";', f.read(), re.M)
    if bus_type != ["CAN FD"]:
        errors.append(f"BusType: DBC {bus_type!r} != ['CAN FD']")
    codec = {m["name"]: m for m in table}
    dbc_names = {f.name for f in db.frames}
    for name in sorted(dbc_names - codec.keys()):
        errors.append(f"{name}: in the DBC, missing from the codec")
    for name in sorted(codec.keys() - dbc_names):
        errors.append(f"{name}: in the codec, missing from the DBC")

    for frame in db.frames:
        m = codec.get(frame.name)
        if m is None:
            continue
        where = frame.name

        def expect(what, dbc_value, codec_value):
            if dbc_value != codec_value:
                errors.append(f"{where}: {what}: DBC {dbc_value!r} != codec {codec_value!r}")

        expect("id", frame.arbitration_id.id, m["id"])
        expect("extended", bool(frame.arbitration_id.extended), m["extended"])
        expect("FD (VFrameFormat)", bool(frame.is_fd), m["fd"])
        expect("VFrameFormat", frame.attributes.get("VFrameFormat"),
               "StandardCAN_FD" if m["fd"] else "StandardCAN")
        expect("CANFD_BRS", str(frame.attribute("CANFD_BRS", db)), "1" if m["brs"] else "0")
        expect("dlc", frame.size, m["dlc"])
        expect("sender", list(frame.transmitters), [m["sender"]])
        receivers = set()
        for s in frame.signals:
            receivers.update(s.receivers)
        expect("receivers", sorted(receivers), sorted(m["receivers"]))
        expect("cycle time ms", int(frame.cycle_time or 0), int(m["cycle_time_ms"]))
        send_type = frame.attribute("GenMsgSendType", db)
        want_type = ("Event" if m["cycle_time_ms"] == 0 else
                     "CyclicAndEvent" if m["min_interval_ms"] else "Cyclic")
        expect("GenMsgSendType", send_type, want_type)
        expect("GenMsgDelayTime", int(frame.attribute("GenMsgDelayTime", db) or 0),
               int(m["min_interval_ms"]))
        expect("GenMsgStartDelayTime",
               int(frame.attribute("GenMsgStartDelayTime", db) or 0), int(m["cycle_offset_ms"]))
        expect("HalemuSyncTicks", int(frame.attribute("HalemuSyncTicks", db) or 0),
               m["sync_ticks"])
        expect("HalemuE2EDataId", int(frame.attribute("HalemuE2EDataId", db) or 0),
               m["e2e_data_id"])

        sigs = {s["name"]: s for s in m["signals"]}
        dbc_sigs = {s.name for s in frame.signals}
        for n in sorted(dbc_sigs - sigs.keys()):
            errors.append(f"{where}.{n}: in the DBC, missing from the codec")
        for n in sorted(sigs.keys() - dbc_sigs):
            errors.append(f"{where}.{n}: in the codec, missing from the DBC")
        for s in frame.signals:
            c = sigs.get(s.name)
            if c is None:
                continue
            where = f"{frame.name}.{s.name}"
            # canmatrix stores Intel start bits as the LSB, as the DBC writes them
            expect("start bit", s.start_bit, c["start_bit"])
            expect("length", s.size, c["length"])
            expect("little endian", bool(s.is_little_endian), c["little_endian"])
            expect("signed", bool(s.is_signed), c["is_signed"])
            for what, dv, cv in (("factor", s.factor, c["factor"]),
                                 ("offset", s.offset, c["offset"]),
                                 ("min", s.min, c["min"]), ("max", s.max, c["max"])):
                if not close(dv, cv):
                    errors.append(f"{where}: {what}: DBC {float(dv)!r} != codec {cv!r}")
            expect("unit", s.unit or "", c["unit"])
            where = frame.name

    for e in errors:
        print("dbc_check:", e)
    n_sigs = sum(len(m["signals"]) for m in table)
    print(f"dbc_check: {len(db.frames)} DBC messages, {len(table)} codec messages, "
          f"{n_sigs} codec signals: {len(errors)} differences")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
