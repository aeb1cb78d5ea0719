# SPDX-License-Identifier: MIT
"""`halemu view DIR` on every kind of folder a command leaves (issue 24): a comparison of two
engines and of three, a campaign and a population, each made here against the stand-in
controller on a 0.3 s seated world. The page `view --write` writes replays one of DIR's runs:
its embedded summary must be that run's summary.json, the run this script picks from the
folder's own table (the first engine's nominal run; the campaign's and population's first
failing run, else their first). `view --report` rewrites a three engines' pair reports and
refuses a population's folder with exit 2 naming it.

Usage: view_folders_check.py HALEMU FAKE_CONTROLLER
"""
import html.parser
import json
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import short_world  # noqa: E402

HALEMU, FAKE = sys.argv[1], sys.argv[2]

SCENARIO = short_world.scenario("view-test")

CAMPAIGN = """name: view-test
scenarios: [short.yaml]
seeds: [1]
nominal: true
triggers:
  - {at_s: 0.1}
faults:
  - {id: S8, target: shoe_l}
"""

POPULATION = """name: view-test
scenario: short.yaml
mass_kg: [60, 90]
parameters:
  height_m: {uniform: [1.60, 1.80]}
"""

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def halemu(*args, ok=(0, 1)):
    r = subprocess.run([HALEMU, *args], capture_output=True, text=True, timeout=240)
    if r.returncode not in ok:
        sys.exit(f"halemu {' '.join(args)}: exit {r.returncode}\n{r.stdout}\n{r.stderr}")
    return r


class DataScript(html.parser.HTMLParser):
    """The text of <script id="halemu-data">."""

    def __init__(self):
        super().__init__()
        self.inside, self.text = False, ""

    def handle_starttag(self, tag, attrs):
        self.inside = tag == "script" and ("id", "halemu-data") in attrs

    def handle_endtag(self, tag):
        self.inside = False

    def handle_data(self, data):
        if self.inside:
            self.text += data


def page_summary(page):
    p = DataScript()
    p.feed(open(page, encoding="utf-8").read())
    return json.loads(p.text)["summary"]


def viewed(kind, folder, want_run, work):
    """view --write of `folder` replays `want_run` (a run folder)."""
    page = os.path.join(work, kind + ".html")
    r = halemu("view", folder, "--write", page, ok=(0,))
    check(os.path.isfile(page), f"{kind}: view --write wrote the page")
    got = page_summary(page)
    want = json.load(open(os.path.join(want_run, "summary.json")))
    check(got == want, f"{kind}: the page replays {want_run} (its summary.json)")
    said = r.stderr.strip()
    check("replaying" in said and os.path.basename(want_run) in said,
          f"{kind}: stderr names the replayed run: {said}")


def first_failing_else_first(folder, rows):
    runs = [os.path.join(folder, r["out"]) for r in rows
            if r.get("out") and os.path.isfile(os.path.join(folder, r["out"], "summary.json"))]
    failing = [os.path.join(folder, r["out"]) for r in rows
               if r.get("out") and r.get("pass") is False and
               os.path.isfile(os.path.join(folder, r["out"], "summary.json"))]
    return (failing or runs)[0]


def main():
    work = tempfile.mkdtemp(prefix="halemu-view-folders-")
    open(os.path.join(work, "short.yaml"), "w").write(SCENARIO)
    open(os.path.join(work, "campaign.yaml"), "w").write(CAMPAIGN)
    open(os.path.join(work, "population.yaml"), "w").write(POPULATION)
    common = ["--firmware", FAKE, "--no-progress"]

    # two engines: the first engine's nominal run
    two = os.path.join(work, "two")
    halemu("compare", os.path.join(work, "short.yaml"), "--runs", "0", "--jobs", "2",
           "--out", two, *common)
    c = json.load(open(os.path.join(two, "comparison.json")))
    nominal = [r for r in c["runs"] if r["kind"] == "nominal" and r["backend"] == c["backends"][0]]
    check(len(nominal) == 1, f"two engines: one nominal run of {c['backends'][0]}")
    viewed("two engines", two, os.path.join(two, nominal[0]["dir"]), work)

    # three engines: the first pair's first engine's nominal run, which is the first engine's
    three = os.path.join(work, "three")
    halemu("compare", os.path.join(work, "short.yaml"), "--backends", "bullet,ode,mujoco",
           "--runs", "0", "--jobs", "2", "--out", three, *common)
    c3 = json.load(open(os.path.join(three, "comparison.json")))
    check(c3["backends"] == ["bullet", "ode", "mujoco"] and len(c3["pairs"]) == 3,
          "three engines: comparison.json lists three engines and three pairs")
    pair_dir = os.path.dirname(os.path.join(three, c3["pairs"][0]["comparison"]))
    pc = json.load(open(os.path.join(pair_dir, "comparison.json")))
    nominal = [r for r in pc["runs"] if r["kind"] == "nominal" and r["backend"] == "bullet"]
    want = os.path.normpath(os.path.join(pair_dir, nominal[0]["dir"]))
    check(os.path.dirname(want) == os.path.join(three, "runs"),
          f"three engines: the pair's bullet run is the shared {want}")
    viewed("three engines", three, want, work)
    # --report: every pair's report.html again
    reports = [os.path.join(os.path.dirname(os.path.join(three, p["comparison"])), "report.html")
               for p in c3["pairs"]]
    for f in reports:
        os.remove(f)
    halemu("view", three, "--report", ok=(0,))
    check(all(os.path.isfile(f) for f in reports), "three engines: view --report rewrote the "
          "three pairs' report.html")

    # a campaign: its first failing run, else its first
    camp = os.path.join(work, "campaign")
    halemu("campaign", os.path.join(work, "campaign.yaml"), "--jobs", "2", "--out", camp, *common)
    rows = json.load(open(os.path.join(camp, "campaign.json")))["rows"]
    check(len(rows) == 2, f"campaign: 2 rows ({len(rows)})")
    viewed("campaign", camp, first_failing_else_first(camp, rows), work)

    # a population: the same over its wearers
    pop = os.path.join(work, "population")
    halemu("population", os.path.join(work, "population.yaml"), "--n", "2", "--jobs", "2",
           "--out", pop, *common)
    wearers = json.load(open(os.path.join(pop, "population.json")))["wearers"]
    check(len(wearers) == 2, f"population: 2 wearers ({len(wearers)})")
    viewed("population", pop, first_failing_else_first(pop, wearers), work)
    r = halemu("view", pop, "--report", ok=(2,))
    check(pop in r.stderr and "population" in r.stderr,
          f"population: view --report exits 2 naming the folder: {r.stderr.strip()}")

    if failures:
        print(f"{len(failures)} failed; outputs kept in {work}")
        return 1
    shutil.rmtree(work)
    return 0


if __name__ == "__main__":
    sys.exit(main())
