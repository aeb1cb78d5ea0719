#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""The command line's output modes, process level (docs/running.md, "Output"):

- `halemu run|compare|campaign --json` prints exactly one JSON object on stdout (Python's
  strict parser), whose folder, pass / fail, verdicts and figures are those of the files the
  command wrote (summary.json, comparison.json, campaign.json, read here independently);
- `--quiet` prints nothing at all on success, and only the error (stderr) on bad input;
- `halemu --help` and every subcommand's help list every option, each valued option with
  its default (CLI11's `=VALUE`, or a description that says what the default is).

Against the stand-in controller (run_fake_controller), 0.3 s seated scenario.
usage: cli_output_check.py HALEMU FAKE_CONTROLLER
"""
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import short_world  # noqa: E402

HALEMU, FAKE = sys.argv[1], sys.argv[2]
SCENARIO = short_world.scenario("cli-test")
failures = []


def check(cond, what):
    if not cond:
        failures.append(what)
        print("FAIL: " + what)


def halemu(*args):
    env = {k: v for k, v in os.environ.items() if not k.startswith("HALEMU")}
    return subprocess.run([HALEMU, *args], capture_output=True, text=True, env=env, timeout=300)


def one_json_object(text, what):
    """stdout holds one JSON object and nothing else."""
    try:
        obj = json.loads(text)
    except json.JSONDecodeError as e:
        check(False, f"{what}: stdout is not one JSON object ({e}): {text[:300]!r}")
        return {}
    check(isinstance(obj, dict), f"{what}: a JSON object")
    check(text.count("\n") == 1 and text.endswith("\n"), f"{what}: one line")
    return obj


root = tempfile.mkdtemp(prefix="halemu-cli-output-")
try:
    scenario = os.path.join(root, "short.yaml")
    with open(scenario, "w") as f:
        f.write(SCENARIO)

    # ---- run --json: the summary's folder, pass and verdicts ----
    out = os.path.join(root, "run")
    r = halemu("run", scenario, "--firmware", FAKE, "--out", out, "--json")
    check(r.returncode == 0, f"run --json exit {r.returncode}: {r.stderr}")
    check(r.stderr == "", f"run --json printed on stderr: {r.stderr!r}")
    j = one_json_object(r.stdout, "run --json")
    with open(os.path.join(out, "summary.json")) as f:
        summary = json.load(f)
    check(j.get("command") == "run" and j.get("exit_code") == r.returncode, "run --json: command, exit_code")
    check(j.get("out_dir") == out and j.get("summary") == os.path.join(out, "summary.json"), "run --json: out_dir, summary")
    check(j.get("report") == os.path.join(out, "report.html") and os.path.isfile(j["report"]), "run --json: report")
    for key in ("scenario", "pass", "verdicts", "failures", "deadline_misses", "sim_time_s", "command_line"):
        check(j.get(key) == summary[key], f"run --json: {key} {j.get(key)!r} vs summary.json {summary[key]!r}")
    check(len(j.get("verdicts", [])) == 2 and all(v["pass"] for v in j["verdicts"]), "run --json: two passed verdicts")

    # ---- run --quiet: nothing on success, the error only on bad input ----
    r = halemu("run", scenario, "--firmware", FAKE, "--out", os.path.join(root, "quiet"), "--quiet")
    check(r.returncode == 0 and r.stdout == "" and r.stderr == "",
          f"run --quiet on a pass: exit {r.returncode}, stdout {r.stdout!r}, stderr {r.stderr!r}")
    check(os.path.isfile(os.path.join(root, "quiet", "report.html")), "run --quiet still writes its outputs")
    r = halemu("run", os.path.join(root, "nope.yaml"), "--firmware", FAKE, "--quiet")
    check(r.returncode == 2 and r.stdout == "" and "nope.yaml" in r.stderr,
          f"run --quiet on bad input: exit {r.returncode}, stdout {r.stdout!r}, stderr {r.stderr!r}")
    r = halemu("run", os.path.join(root, "nope.yaml"), "--firmware", FAKE, "--json")
    j = one_json_object(r.stdout, "run --json on bad input")
    check(r.returncode == 2 and j.get("exit_code") == 2 and j.get("pass") is False and j.get("summary") is None,
          f"run --json on bad input: {r.returncode} {j}")

    # ---- compare --json: comparison.json's result and verdict agreement ----
    out = os.path.join(root, "compare")
    r = halemu("compare", scenario, "--runs", "0", "--jobs", "2", "--firmware", FAKE, "--out", out, "--json")
    j = one_json_object(r.stdout, "compare --json")
    with open(os.path.join(out, "comparison.json")) as f:
        comparison = json.load(f)
    check(r.returncode == comparison["exit_code"] == j.get("exit_code"), "compare --json: exit code")
    check(j.get("out_dir") == out and j.get("report") == os.path.join(out, "report.html"), "compare --json: out_dir, report")
    check(os.path.isfile(os.path.join(out, "report.html")), "compare wrote report.html")
    for key in ("scenario", "backends", "result", "consistent", "verdicts_agree", "verdicts", "reasons"):
        check(j.get(key) == comparison[key], f"compare --json: {key}")
    check(j.get("pass") == (comparison["result"] == "consistent"), "compare --json: pass")
    r = halemu("compare", scenario, "--runs", "0", "--jobs", "2", "--firmware", FAKE, "--out", out, "--quiet")
    check(r.returncode == 0 and r.stdout == "" and r.stderr == "",
          f"compare --quiet: exit {r.returncode}, stdout {r.stdout!r}, stderr {r.stderr!r}")

    # ---- campaign --json: campaign.json's figures and failing rows ----
    camp = os.path.join(root, "c.yaml")
    with open(camp, "w") as f:
        f.write(f"name: c\nscenarios: [{scenario}]\nseeds: [1, 2]\nnominal: true\n")
    out = os.path.join(root, "campaign")
    r = halemu("campaign", camp, "--jobs", "2", "--firmware", FAKE, "--out", out, "--json")
    j = one_json_object(r.stdout, "campaign --json")
    with open(os.path.join(out, "campaign.json")) as f:
        cj = json.load(f)
    check(r.returncode == 0 and j.get("exit_code") == 0, f"campaign --json exit {r.returncode}: {r.stderr}")
    for key in ("name", "runs", "completed", "failed", "pass", "by_fault", "by_trigger"):
        check(j.get(key) == cj[key], f"campaign --json: {key}")
    check(j.get("failures") == [row for row in cj["rows"] if not row["pass"]], "campaign --json: failures")
    check(j.get("out_dir") == out and os.path.isfile(j.get("report") or ""), "campaign --json: out_dir, report")
    r = halemu("campaign", camp, "--jobs", "2", "--firmware", FAKE, "--out", out, "--quiet")
    check(r.returncode == 0 and r.stdout == "" and r.stderr == "",
          f"campaign --quiet: exit {r.returncode}, stdout {r.stdout!r}, stderr {r.stderr!r}")

    # ---- the help: every option, valued ones with their default ----
    top = halemu("--help").stdout
    subcommands = re.findall(r"^  (\w+)\s{2,}", top.split("Subcommands:")[1], re.M)
    check({"run", "compare", "view", "bench", "campaign"} <= set(subcommands), f"halemu --help lists {subcommands}")
    for sub in [[s] for s in subcommands] + [["campaign", "merge"]]:
        text = halemu(*sub, "--help").stdout
        lines = text.split("Options:")[1].split("Subcommands:")[0].splitlines()
        for i, line in enumerate(lines):
            m = re.match(r"^  (-\S+(?: [A-Z]\S*(?: [^ ].*?)?)?)(?:\s{2,}(.*))?$", line)
            if not m:
                continue
            head, desc = m.group(1), m.group(2) or (lines[i + 1].strip() if i + 1 < len(lines) else "")
            valued = re.search(r" (TEXT|INT|UINT|FLOAT)\b", head)
            if valued and "=" not in head and "REQUIRED" not in head:
                check("default" in desc, f"halemu {' '.join(sub)} --help: {head.split()[0]} has no default: {desc!r}")
        if sub[0] in ("run", "compare") or sub == ["campaign"]:
            check("--quiet" in text and "--json" in text, f"halemu {' '.join(sub)} --help lists --quiet and --json")
finally:
    if not failures:
        shutil.rmtree(root, ignore_errors=True)

print("FAIL" if failures else "PASS", f"cli output modes ({len(failures)} failed checks)")
sys.exit(1 if failures else 0)
