#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# A campaign on a real Slurm (docs/cluster.md): a throwaway single-node cluster of Debian's
# munged, slurmctld and slurmd (slurm_cluster.sh), the 20-run worlds/campaigns/slurm-ci.yaml
# submitted with `halemu campaign --slurm` as a job array, merged by the dependent job, and
# the merged table checked against the one `--jobs 2` writes locally, run for run (the
# columns that name folders or wall time aside; the replay commands equal once the folder is
# substituted). Then a second submission with one array task scancel'ed while it runs: the
# merge must name that shard and why, `status` must say failed, and `--resume` (the task's
# own command, rerun) must complete the table without rerunning the runs already complete.
# Usage: slurm_campaign_test.sh HALEMU SOURCE_DIR WORK_DIR (as root: slurmd runs the jobs).
set -euo pipefail
halemu=$1 src=$2 work=$3
campaign=$src/worlds/campaigns/slurm-ci.yaml
here=$(cd "$(dirname "$0")" && pwd)
source "$here/slurm_cluster.sh"

rm -rf "$work"
mkdir -p "$work"
StartTestCluster "$work/cluster"

# the table without the columns that name folders or wall time: run..not_judged
Table() {
  /usr/bin/python3 - "$1" "$2" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1] + "/campaign.csv")))
for r in rows:
    cmd = r["command"].replace(sys.argv[2], "DIR")
    print("|".join([r[k] for k in ("run", "index", "scenario", "seed", "faults", "fault_ids",
          "trigger", "pass", "exit_code", "failed_verdicts", "detection_latency_s",
          "first_seen_latency_s", "not_judged")] + [cmd]))
PY
}

# --- the reference: the same campaign locally, two runs at a time
"$halemu" campaign "$campaign" --jobs 2 --out "$work/local" --no-progress -q ||
  fail "the local campaign did not pass (see $work/local/report.md)"
Table "$work/local" "$work/local/runs" >"$work/local.table"
[ "$(wc -l <"$work/local.table")" -eq 20 ] || fail "the local table has $(wc -l <"$work/local.table") rows, not 20"

# --- 1: the whole campaign as a job array of 4 tasks (5 runs each) and the merge job
"$halemu" campaign "$campaign" --slurm --array-max 4 --time 20 --out "$work/array" |
  tee "$work/submit1.out"
grep -q '^#SBATCH --array=1-4$' "$work/array/slurm/array.sbatch" || fail "array.sbatch: no --array=1-4"
grep -q -- '--shard --out' "$work/array/slurm/array.sbatch" || fail "array.sbatch: the tasks do not take their shard from Slurm"
WaitIdle 600
[ -f "$work/array/campaign.csv" ] || { cat "$work/array"/slurm/*.out; fail "no merged campaign.csv"; }
# the merged rows name runs in four shard folders: substitute each
/usr/bin/python3 - "$work/array" >"$work/array.table" <<'PY'
import csv, re, sys
for r in csv.DictReader(open(sys.argv[1] + "/campaign.csv")):
    cmd = re.sub(re.escape(sys.argv[1]) + r"/shards/\d+/runs", "DIR", r["command"])
    print("|".join([r[k] for k in ("run", "index", "scenario", "seed", "faults", "fault_ids",
          "trigger", "pass", "exit_code", "failed_verdicts", "detection_latency_s",
          "first_seen_latency_s", "not_judged")] + [cmd]))
PY
diff "$work/local.table" "$work/array.table" || fail "the merged Slurm table differs from the local one"
grep -q '"missing_shards": \[\]' "$work/array/campaign.json" || fail "missing shards in a complete merge"
grep -q 'tests="20" failures="0" errors="0"' "$work/array/campaign.junit.xml" || fail "campaign.junit.xml"
"$halemu" campaign status "$work/array" | tee "$work/status1.out" || fail "status of a finished array: not done"
grep -q '^overall: done: 4 done' "$work/status1.out" || fail "status: not 4 shards done"
# the merged page links each run's report on the shared folder, relative
grep -q '"out": "shards/1/runs/r0000"' "$work/array/campaign.json" || fail "merged rows do not link shards/1/runs/r0000"
echo "PASS 1: the job array's merged table equals the local --jobs 2 table"

# --- 2: one array task cancelled mid-run, then --resume completes the table
"$halemu" campaign "$campaign" --slurm --array-max 2 --time 20 --out "$work/cancel" |
  tee "$work/submit2.out"
job=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["array_job_id"])' "$work/cancel/slurm.json")
# task 2 once it runs and has finished at least one run (so resume has something to skip)
t=0
until [ -n "$(ls "$work"/cancel/shards/2/runs/*/summary.json 2>/dev/null)" ]; do
  sleep 0.5
  t=$((t + 1))
  [ "$t" -lt 600 ] || fail "task 2 never finished a run"
done
scancel "${job}_2"
echo "scancel ${job}_2"
WaitIdle 600
[ -f "$work/cancel/campaign.json" ] || { cat "$work/cancel"/slurm/*.out; fail "no merged table after the cancel"; }
/usr/bin/python3 - "$work/cancel/campaign.json" <<'PY' || fail "the merge does not say which shard is missing and why"
import json, sys
c = json.load(open(sys.argv[1]))
m = c["missing_shards"]
assert len(m) == 1 and m[0]["shard"] == "2/2" and "CANCELLED" in m[0]["reason"], m
assert c["missing_runs"] > 0 and c["pass"] is False, (c["missing_runs"], c["pass"])
print("merge: shard", m[0]["shard"], "missing:", m[0]["reason"], "-", c["missing_runs"], "runs")
PY
grep -q 'errors="[1-9]' "$work/cancel/campaign.junit.xml" || fail "the missing runs are not errors in campaign.junit.xml"
"$halemu" campaign status "$work/cancel" | tee "$work/status2.out" && fail "status exit 0 with a cancelled shard"
grep -Eq '^2 +failed .*CANCELLED' "$work/status2.out" || fail "status: shard 2 is not 'failed ... CANCELLED'"
before=$(ls -d "$work"/cancel/shards/2/runs/*/summary.json | wc -l)
# --resume through Slurm: only the unfinished shard is resubmitted, as task 2 of 2
rm -f "$work/cancel/campaign.json"
"$halemu" campaign "$campaign" --slurm --resume --array-max 2 --time 20 --out "$work/cancel" |
  tee "$work/resume.out"
grep -q '^#SBATCH --array=2$' "$work/cancel/slurm/array-resume.sbatch" || fail "the resubmission is not task 2 alone"
WaitIdle 600
[ -f "$work/cancel/campaign.json" ] || { cat "$work/cancel"/slurm/*.out; fail "no merged table after the resume"; }
resumed=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["resumed"])' "$work/cancel/shards/2/campaign.json")
[ "$resumed" -ge 1 ] && [ "$resumed" -le "$before" ] || fail "resumed $resumed runs, $before were complete"
"$halemu" campaign status "$work/cancel" | tee "$work/status3.out" || fail "status after the resume: not done"
"$halemu" campaign merge --out "$work/cancel" || fail "the merge after --resume does not pass"
/usr/bin/python3 - "$work/cancel" >"$work/cancel.table" <<'PY'
import csv, re, sys
for r in csv.DictReader(open(sys.argv[1] + "/campaign.csv")):
    cmd = re.sub(re.escape(sys.argv[1]) + r"/shards/\d+/runs", "DIR", r["command"])
    print("|".join([r[k] for k in ("run", "index", "scenario", "seed", "faults", "fault_ids",
          "trigger", "pass", "exit_code", "failed_verdicts", "detection_latency_s",
          "first_seen_latency_s", "not_judged")] + [cmd]))
PY
diff "$work/local.table" "$work/cancel.table" || fail "the resumed table differs from the local one"
echo "PASS 2: shard 2 cancelled, named by the merge; --resume reran $((10 - resumed)) of its 10 runs and completed the table"
