#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A population on a real Slurm (docs/cluster.md): a throwaway single-node cluster of Debian's
# munged, slurmctld and slurmd (slurm_cluster.sh); 4 wearers of a small population on a short
# trial (worlds/intent/clinical-trial.yaml cut to 8 s, written by this test) submitted with
# `halemu population --slurm` as a job array of 2 tasks, merged by the dependent job
# (`halemu population merge`), and the merged population.csv checked against the one
# `--jobs 2` writes locally, row for row (the folders substituted): the same seed gives the
# same wearers and the same outcomes sharded or not. Then a second submission with one array
# task scancel'ed while it runs: the merge must name that shard and why, `halemu population
# status` must say failed, and `--slurm --resume` must resubmit that task alone and complete
# the table without rerunning the wearer already complete. Then bad input exits 2.
# Usage: slurm_population_test.sh HALEMU SOURCE_DIR WORK_DIR (as root: slurmd runs the jobs).
set -euo pipefail
halemu=$1 src=$2 work=$3
here=$(cd "$(dirname "$0")" && pwd)
source "$here/slurm_cluster.sh"

started=$(date +%s)

rm -rf "$work"
mkdir -p "$work"

source "$here/population_ci.sh"
WritePopulation "$src" "$work"
population=$work/ci.yaml

StartTestCluster "$work/cluster"

# --- the reference: the population locally, two wearers at a time (exit 1: wearers fail on
# an 8 s trial, which is not what is tested here)
rc=0
"$halemu" population "$population" --n 4 --jobs 2 --out "$work/local" --no-progress -q || rc=$?
[ "$rc" -le 1 ] || fail "the local population exited $rc"
Table "$work/local" >"$work/local.table"
[ "$(wc -l <"$work/local.table")" -eq 5 ] || fail "the local table has $(wc -l <"$work/local.table") lines, not 1 + 4"

# --- 1: the population as a job array of 2 tasks (2 wearers each) and the merge job
"$halemu" population "$population" --n 4 --slurm --array-max 2 --time 10 --out "$work/array" |
  tee "$work/submit1.out"
grep -q '^#SBATCH --array=1-2$' "$work/array/slurm/array.sbatch" || fail "array.sbatch: no --array=1-2"
grep -q -- '--n 4 --seed 1 --shard --out' "$work/array/slurm/array.sbatch" ||
  fail "array.sbatch: the tasks do not sample the whole population and take their shard from Slurm"
grep -q 'population merge --out' "$work/array/slurm/merge.sbatch" || fail "merge.sbatch: no population merge"
WaitIdle 300 1
[ -f "$work/array/population.csv" ] || { cat "$work/array"/slurm/*.out; fail "no merged population.csv"; }
Table "$work/array" >"$work/array.table"
diff "$work/local.table" "$work/array.table" || fail "the merged Slurm population.csv differs from the local one"
/usr/bin/python3 - "$work/array/population.json" "$work/array/shards/1/population.json" <<'PY' || fail "merged population.json"
import json, sys
m, s = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
assert m["shard"] == "merged" and m["missing_shards"] == [] and m["missing"] == 0, m["missing_shards"]
assert m["n"] == 4 and m["sampled"] == 4 and m["completed"] == 4, (m["n"], m["completed"])
assert s["shard"] == "1/2" and s["n"] == 2 and s["sampled"] == 4, (s["shard"], s["n"])
assert [w["wearer"] for w in s["wearers"]] == ["w000", "w002"], s["wearers"]
assert m["wearers"][2]["out"].endswith("/shards/1/runs/w002"), m["wearers"][2]["out"]
PY
grep -q 'testsuites name="population.small-ci" tests="4"' "$work/array/population.junit.xml" ||
  fail "population.junit.xml: not 4 test cases"
grep -q 'errors="0"' "$work/array/population.junit.xml" || fail "population.junit.xml: errors in a complete merge"
"$halemu" population status "$work/array" | tee "$work/status1.out" || fail "status of a finished array: not done"
grep -q '^overall: done: 2 done' "$work/status1.out" || fail "status: not 2 shards done"
echo "PASS 1: the job array's merged population.csv equals the local --jobs 2 one"

# --- 2: one array task cancelled mid-run, then --slurm --resume completes the table
"$halemu" population "$population" --n 4 --slurm --array-max 2 --time 10 --out "$work/cancel" |
  tee "$work/submit2.out"
job=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["array_job_id"])' "$work/cancel/slurm.json")
# task 2 once it has finished its first wearer (so the resume has one to skip)
t=0
until [ -f "$work/cancel/shards/2/runs/w001/summary.json" ]; do
  sleep 0.2
  t=$((t + 1))
  [ "$t" -lt 1500 ] || fail "task 2 never finished its first wearer"
done
scancel "${job}_2"
echo "scancel ${job}_2"
WaitIdle 300 1
[ -f "$work/cancel/population.json" ] || { cat "$work/cancel"/slurm/*.out; fail "no merged table after the cancel"; }
/usr/bin/python3 - "$work/cancel/population.json" <<'PY' || fail "the merge does not say which shard is missing and why"
import json, sys
p = json.load(open(sys.argv[1]))
m = p["missing_shards"]
assert len(m) == 1 and m[0]["shard"] == "2/2" and "CANCELLED" in m[0]["reason"], m
assert p["missing"] >= 1 and p["pass"] is False, (p["missing"], p["pass"])
w3 = p["wearers"][3]
assert w3["failed"].startswith("not run: shard 2/2") and w3["exit_code"] == -1, w3["failed"]
print("merge: shard", m[0]["shard"], "missing:", m[0]["reason"], "-", p["missing"], "wearer(s)")
PY
grep -q 'errors="[1-9]' "$work/cancel/population.junit.xml" || fail "the missing wearers are not errors in population.junit.xml"
"$halemu" population status "$work/cancel" | tee "$work/status2.out" && fail "status exit 0 with a cancelled shard"
grep -Eq '^2 +failed .*CANCELLED' "$work/status2.out" || fail "status: shard 2 is not 'failed ... CANCELLED'"
rm -f "$work/cancel/population.json"
w001_before=$(stat -c %y "$work/cancel/shards/2/runs/w001/summary.json")
"$halemu" population "$population" --n 4 --slurm --resume --array-max 2 --time 10 --out "$work/cancel" |
  tee "$work/resume.out"
grep -q '^#SBATCH --array=2$' "$work/cancel/slurm/array-resume.sbatch" || fail "the resubmission is not task 2 alone"
WaitIdle 300 1
[ -f "$work/cancel/population.json" ] || { cat "$work/cancel"/slurm/*.out; fail "no merged table after the resume"; }
# w001 was complete before the cancel: resumed, not run again
[ "$(stat -c %y "$work/cancel/shards/2/runs/w001/summary.json")" = "$w001_before" ] ||
  fail "w001 (complete before the cancel) was run again"
resumed=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["resumed"])' "$work/cancel/shards/2/population.json")
[ "$resumed" -eq 1 ] || fail "shard 2 resumed $resumed wearers, not 1 (w001)"
"$halemu" population status "$work/cancel" | tee "$work/status3.out" || fail "status after the resume: not done"
Table "$work/cancel" >"$work/cancel.table"
diff "$work/local.table" "$work/cancel.table" || fail "the resumed population.csv differs from the local one"
echo "PASS 2: shard 2 cancelled, named by the merge; --slurm --resume completed the table"

# --- 3: bad input exits 2 and says why
for bad in "--shard 3/2" "--shard x" "--slurm --shard 1/2" "--slurm --list"; do
  rc=0
  # shellcheck disable=SC2086
  "$halemu" population "$population" --n 4 $bad --out "$work/bad" >/dev/null 2>"$work/bad.err" || rc=$?
  [ "$rc" -eq 2 ] || fail "population $bad: exit $rc, not 2"
  grep -q -- '--shard\|--slurm' "$work/bad.err" || fail "population $bad: no clear message ($(cat "$work/bad.err"))"
done
rc=0
"$halemu" population "$population" --n 5 --slurm --resume --array-max 2 --out "$work/cancel" >/dev/null 2>"$work/bad.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q 'not --n 5' "$work/bad.err" || fail "a resubmission with another --n: exit $rc ($(cat "$work/bad.err"))"
rc=0
"$halemu" population "$population" --n 4 --seed 2 --slurm --resume --array-max 2 --out "$work/cancel" >/dev/null 2>"$work/bad.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q 'is of --seed 1, not 2' "$work/bad.err" || fail "a resubmission with another --seed: exit $rc ($(cat "$work/bad.err"))"
rc=0
"$halemu" population merge --out "$work/bad-merge" "$work/local" "$work/array/shards/1" 2>"$work/bad.err" || rc=$?
[ "$rc" -eq 2 ] && grep -q 'in two of the shards' "$work/bad.err" || fail "a merge of overlapping shards: exit $rc"
echo "PASS 3: bad input exits 2"
echo "wall time: $(($(date +%s) - started)) s"
