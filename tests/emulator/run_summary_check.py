#!/usr/bin/python3
# SPDX-License-Identifier: MIT
"""Checks a `halemu run` summary.json against the contract of docs/outputs.md with a real JSON
parser, then prints selected fields as KEY=VALUE lines (one per line, newlines in values
escaped as \\n) for the C++ test to assert on. Exit 1 with a message naming the field when
the contract does not hold."""
import json
import sys

# field -> type(s) required at the top level
TOP = {
    "halemu_version": str, "scenario": str, "scenario_file": str, "backend": str,
    "body_model": str,
    "bus": dict, "mode": str, "seed": int, "sim_time_s": (int, float),
    "wall_time_s": (int, float), "real_time_factor": (int, float), "phases": list,
    "verdicts": list, "deadline_misses": int, "firmware": dict, "events": list,
    "interrupted": bool, "failures": list, "pass": bool, "command_line": str,
    "commands": dict, "periods": int, "faults": list,
}
BUS = {
    "transport": str, "interface": str, "bitrate_bps": int, "load_max": (int, float),
    "load_mean": (int, float), "frames": int, "error_frames": int,
}
FIRMWARE = {"path": str, "stderr_tail": str}
VERDICT = {"name": str, "pass": bool, "unit": str}
FAULT = {"label": str, "id": str, "target": str, "spec": str, "applied": bool,
         "first_seen_bits": str, "expected_bits": str, "bus_states": list}


def need(obj, spec, where):
    for key, kind in spec.items():
        if key not in obj:
            sys.exit(f"{where}: missing field '{key}'")
        if not isinstance(obj[key], kind) or (kind is int and isinstance(obj[key], bool)):
            sys.exit(f"{where}.{key}: wrong type {type(obj[key]).__name__}")


def main():
    with open(sys.argv[1], encoding="utf-8") as f:
        s = json.load(f)
    need(s, TOP, "summary")
    need(s["bus"], BUS, "summary.bus")
    need(s["firmware"], FIRMWARE, "summary.firmware")
    if "exit_code" not in s["firmware"]:
        sys.exit("summary.firmware: missing field 'exit_code'")
    for i, v in enumerate(s["verdicts"]):
        need(v, VERDICT, f"summary.verdicts[{i}]")
        for key in ("value", "limit"):
            if key not in v or not (v[key] is None or isinstance(v[key], (int, float))):
                sys.exit(f"summary.verdicts[{i}].{key}: missing or not a number")
    for i, f in enumerate(s["faults"]):
        need(f, FAULT, f"summary.faults[{i}]")
        for key in ("t_applied", "t_first_seen", "detection_latency_s", "detection_limit_s"):
            if key not in f or not (f[key] is None or isinstance(f[key], (int, float))):
                sys.exit(f"summary.faults[{i}].{key}: missing or not a number")
    for i, p in enumerate(s["phases"]):
        if not isinstance(p.get("phase"), int) or not isinstance(p.get("t"), (int, float)):
            sys.exit(f"summary.phases[{i}]: expected {{phase: int, t: number}}")
    out = {
        "pass": s["pass"], "interrupted": s["interrupted"], "seed": s["seed"],
        "mode": s["mode"], "periods": s["periods"], "sim_time_s": s["sim_time_s"],
        "deadline_misses": s["deadline_misses"], "transport": s["bus"]["transport"],
        "frames": s["bus"]["frames"], "load_max": s["bus"]["load_max"],
        "load_mean": s["bus"]["load_mean"], "verdicts": len(s["verdicts"]),
        "verdicts_pass": all(v["pass"] for v in s["verdicts"]),
        "phase0_t": s["phases"][0]["t"] if s["phases"] else "",
        "phases": len(s["phases"]),
        "firmware_exit_code": s["firmware"]["exit_code"],
        "firmware_status": s["firmware"].get("status", ""),
        "firmware_stderr_tail": s["firmware"]["stderr_tail"],
        "failures": " | ".join(s["failures"]),
        "command_line": s["command_line"],
        "left_accepted": s["commands"]["left_accepted"],
        "left_dropped_e2e": s["commands"]["left_dropped_e2e"],
        "right_accepted": s["commands"]["right_accepted"],
        "right_dropped": s["commands"]["right_dropped"],
        "firmware_args": s["firmware"].get("args", ""),
        "realtime_syncs": (s.get("realtime") or {}).get("syncs", ""),
    }
    for key, value in out.items():
        if isinstance(value, bool):
            value = "true" if value else "false"
        elif value is None:
            value = "null"
        print(f"{key}={str(value)}".replace("\n", "\\n"))


if __name__ == "__main__":
    main()
