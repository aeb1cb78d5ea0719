#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Decodes a candump -l log written by the C++ codec with python3-canmatrix and halemu.dbc,
and checks every signal against the physical value the codec was given (within half a count)
and the value the C++ codec decodes (float precision).

usage: dbc_decode_check.py DBC WRITER_EXE WORKDIR [--fd]
"""
import json
import math
import os
import re
import subprocess
import sys

import canmatrix.formats

LINE = re.compile(r"^\((\d+)\.(\d{6})\) (\S+) ([0-9A-F]{3}|[0-9A-F]{8})#(#[0-9A-F])?([0-9A-F]*)$")


def parse_candump(path):
    frames = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            m = LINE.match(line.strip())
            if not m:
                sys.exit(f"dbc_decode_check: {path}:{n}: not a candump -l line: {line!r}")
            frames.append((int(m.group(4), 16), bytes.fromhex(m.group(6)), m.group(5) is not None))
    return frames


def main():
    dbc, writer, workdir = sys.argv[1:4]
    fd = "--fd" in sys.argv[4:]
    os.makedirs(workdir, exist_ok=True)
    log = os.path.join(workdir, "fd.log" if fd else "classic.log")
    expected = os.path.join(workdir, "fd.json" if fd else "classic.json")
    subprocess.run([writer, log, expected] + (["--fd"] if fd else []), check=True)
    db = canmatrix.formats.loadp_flat(dbc)
    want = json.load(open(expected))["frames"]
    got = parse_candump(log)
    if len(got) != len(want):
        sys.exit(f"dbc_decode_check: {len(got)} frames in the log, {len(want)} expected")
    errors = 0
    for (can_id, data, is_fd), w in zip(got, want):
        frame = db.frame_by_id(canmatrix.ArbitrationId(can_id, extended=False))
        if frame is None or frame.name != w["name"]:
            print(f"dbc_decode_check: id 0x{can_id:03X}: DBC has {frame and frame.name}, "
                  f"codec wrote {w['name']}")
            errors += 1
            continue
        if is_fd != fd:
            print(f"dbc_decode_check: {frame.name}: FD flag {is_fd}, expected {fd}")
            errors += 1
        decoded = frame.decode(data)
        for sig in frame.signals:
            value = float(decoded[sig.name].phys_value)
            cpp = w["cpp"][sig.name]
            if not math.isclose(value, cpp, rel_tol=1e-6, abs_tol=1e-6):
                print(f"dbc_decode_check: {frame.name}.{sig.name}: canmatrix {value} != "
                      f"C++ codec {cpp}")
                errors += 1
            if sig.name in w["inputs"]:
                given = w["inputs"][sig.name]
                half = float(sig.factor) / 2 * (1 + 1e-5) + 1e-9
                if abs(value - given) > half:
                    print(f"dbc_decode_check: {frame.name}.{sig.name}: canmatrix {value}, "
                          f"the codec was given {given} (more than half a count apart)")
                    errors += 1
    n_sig = sum(len(w["cpp"]) for w in want)
    print(f"dbc_decode_check: {len(got)} frames, {n_sig} signals decoded by canmatrix "
          f"({'CAN FD' if fd else 'classic'} log): {errors} differences")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
