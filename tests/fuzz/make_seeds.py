#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
# Writes the fuzz seeds of tests/fuzz/seeds from a real run's can.log (candump -l format,
# docs/outputs.md): windows of periods as fw_can_receive scripts, and frames / candump lines
# for bridge_codec. Usage: make_seeds.py CAN_LOG SEEDS_DIR (the committed seeds came from a
# `halemu run worlds/clinical-trial.yaml` with the real hal-firmware).
import os
import struct
import sys


def parse(line):
    # "(0.001080) userspace 040##16601" -> (t, flags, id, data)
    parts = line.split()
    if len(parts) != 3:
        return None
    frame = parts[2]
    if "##" in frame:
        ident, rest = frame.split("##")
        flags = 0x04 | (0x08 if int(rest[0], 16) & 1 else 0)  # FD (+ BRS)
        payload = bytes.fromhex(rest[1:])
    else:
        ident, rest = frame.split("#")
        flags = 0
        payload = bytes.fromhex(rest) if rest and rest != "R" else b""
    return float(parts[0][1:-1]), flags, int(ident, 16), payload, frame


def main():
    log, out = sys.argv[1], sys.argv[2]
    frames = [f for f in (parse(l) for l in open(log)) if f]
    # periods: from one SYNC (0x040) to the next
    periods, cur = [], []
    for f in frames:
        if f[2] == 0x040 and cur:
            periods.append(cur)
            cur = []
        cur.append(f)
    periods.append(cur)
    can_dir = os.path.join(out, "fw_can_receive")
    codec_dir = os.path.join(out, "bridge_codec")
    os.makedirs(can_dir, exist_ok=True)
    os.makedirs(codec_dir, exist_ok=True)
    # windows of 12 periods spread over the run
    n = len(periods)
    for w, start in enumerate(sorted({1, 2, 100, n // 8, n // 4, n // 2, 3 * n // 4, n - 14})):
        script = bytearray([0])
        for period in periods[start:start + 12]:
            for t, flags, ident, payload, _ in period:
                if ident == 0x040:
                    script += bytes([1, payload[1] if len(payload) > 1 else 0, 0])
                else:
                    script += bytes([0, flags]) + struct.pack("<I", ident)
                    script += bytes([len(payload)]) + payload + bytes([10])
            script += bytes([2])
        with open(os.path.join(can_dir, "run-%d.bin" % w), "wb") as fh:
            fh.write(script)
    # codec: every distinct identifier's first frame, decoded as is (mode 0, raw id)
    seen = {}
    for _, _, ident, payload, text in frames:
        seen.setdefault(ident, (payload, text))
    blob = bytearray([0])
    for ident, (payload, _) in sorted(seen.items()):
        blob += bytes([0xFF]) + struct.pack("<H", ident) + bytes([len(payload)]) + payload
    with open(os.path.join(codec_dir, "decode-run.bin"), "wb") as fh:
        fh.write(blob)
    for k, (ident, (_, text)) in enumerate(sorted(seen.items())):
        with open(os.path.join(codec_dir, "candump-%03x.txt" % ident), "wb") as fh:
            fh.write(b"\x02" + text.encode())
    # encode: every message kind with in-range and out-of-range material
    for kind in range(12):
        with open(os.path.join(codec_dir, "encode-%02d.bin" % kind), "wb") as fh:
            fh.write(bytes([1, kind, 1, 0, 0, 5]) + struct.pack("<ffff", 12.5, -3.25, 1e9, 0.0)
                     + bytes([1, 0, 1, 0, 0, 0]))


if __name__ == "__main__":
    main()
