#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The overhead figures of docs/cluster.md ("Measured overhead"): a throwaway single-node
# cluster (slurm_cluster.sh), three alternating passes of worlds/campaigns/slurm-ci.yaml
# locally (--jobs 2), as 20 and as 2 array tasks, 20 empty array tasks, then one
# clinical-trial run. Root only; a few minutes. Usage: slurm_overhead.sh [WORK_DIR]
set -u
source "$(dirname "$0")/slurm_cluster.sh"
H=${HALEMU:-$(cd "$(dirname "$0")/../../.." && pwd)/build/emulator/app/halemu}
SRC=$(cd "$(dirname "$0")/../../.." && pwd)
C=$SRC/worlds/campaigns/slurm-ci.yaml
W=${1:-/tmp/halemu-slurm-overhead}
rm -rf $W; mkdir -p $W
trap StopCluster EXIT
StartCluster $W/c || exit 1
now() { date +%s.%N; }
waitidle() { while [ -n "$(squeue -h -o %i)" ]; do sleep 0.2; done; }
for k in 1 2 3; do
  echo "pass $k load $(cut -d' ' -f1 /proc/loadavg)"
  t0=$(now); sbatch -Q --array=1-20 --output=/dev/null --wrap true; waitidle; t1=$(now)
  echo "  20 empty tasks: $(echo "$t1 - $t0" | bc) s"
  t0=$(now); $H campaign $C --jobs 2 --out $W/local$k -q; t1=$(now)
  echo "  local --jobs 2: $(echo "$t1 - $t0" | bc) s"
  t0=$(now); $H campaign $C --slurm --array-max 20 --out $W/a20-$k >/dev/null; waitidle; t1=$(now)
  echo "$k a20 $(echo "$t1 - $t0" | bc)" >>$W/elapsed
  echo "  array 20 tasks: $(echo "$t1 - $t0" | bc) s"
  t0=$(now); $H campaign $C --slurm --array-max 2 --out $W/a2-$k >/dev/null; waitidle; t1=$(now)
  echo "$k a2 $(echo "$t1 - $t0" | bc)" >>$W/elapsed
  echo "  array 2 tasks: $(echo "$t1 - $t0" | bc) s"
done
du -sh $W/local1; $H campaign $C --jobs 2 --out $W/keepf --keep failing -q; du -sh $W/keepf
echo "clinical-trial load $(cut -d' ' -f1 /proc/loadavg)"
t0=$(now); $H run $SRC/worlds/clinical-trial.yaml --out $W/ct --no-progress >/dev/null; echo "rc $?"; t1=$(now)
echo "  clinical-trial run: $(echo "$t1 - $t0" | bc) s"
/usr/bin/python3 -c "
import json; s=json.load(open('$W/ct/summary.json')); p=s['performance']
print('  sim', s['sim_time_s'], 'wall', s['wall_time_s'], 'cpu emu', p['emulator_cpu_s'], 'fw', p['firmware_cpu_s'], 'pass', s['pass'])"
du -sh $W/ct
echo "load end $(cat /proc/loadavg)"
# per pass: mean wall and CPU per run; the cores' idle time per array task (slot accounting:
# 2 cores x elapsed - the runs' wall time, over the tasks)
/usr/bin/python3 - "$W" "$(nproc)" <<'PY'
import json, os, sys
w, cores = sys.argv[1], int(sys.argv[2])
for line in open(w + "/elapsed"):
    k, kind, elapsed = line.split()
    d = os.path.join(w, kind + "-" + k)
    try:
        rows = json.load(open(d + "/campaign.json"))["rows"]
    except OSError:
        print("pass", k, kind, "no merged table"); continue
    wall = sum(r["wall_s"] for r in rows)
    cpu = 0.0
    for r in rows:
        p = json.load(open(os.path.join(d, r["out"], "summary.json")))["performance"]
        cpu += p["emulator_cpu_s"] + p["firmware_cpu_s"]
    tasks = int(kind[1:])
    print("pass %s %s: %.1f s, mean wall/run %.2f s, cpu/run %.3f s, idle core-s per task %.2f"
          % (k, kind, float(elapsed), wall / len(rows), cpu / len(rows),
             (cores * float(elapsed) - wall) / tasks))
PY
