#!/bin/sh
# SPDX-License-Identifier: MIT
# Issue 4's acceptance: `halemu run worlds/clinical-trial.yaml` with the real hal-firmware as
# a separate process stands the patient up and sits him down with every verdict passing,
#   userspace:  over the userspace bus (what a machine without kernel CAN uses);
#   socketcan:  over SocketCAN on vcan0, natively or inside user-mode Linux (tools/with-vcan),
#               with candump recording the bus beside the run: every frame halemu logged
#               was seen by candump or counted in its socket's drop counter (candump -d:
#               under user-mode Linux its receive queue can overflow), and candump saw no CAN
#               ID halemu did not log and at most 2 more frames of one (the last frames on the
#               bus after halemu closed its log at the end of the run).
# Usage: clinical_trial_run_test.sh userspace|socketcan HALEMU FIRMWARE WORLDS SUMMARY_CHECK WITH_VCAN
# Exit 77 (skip) only where no vcan0 can be had and user-mode Linux is not installed.
set -u
export LC_ALL=C
mode=$1 halemu=$2 firmware=$3 worlds=$4 check=$5 with_vcan=$6
dir=$(mktemp -d /tmp/halemu-ct-run-XXXXXX) || exit 1
fail() { echo "clinical_trial_run_test ($mode): $*" >&2; [ -f "$dir/out/summary.json" ] && cat "$dir/out/summary.json" >&2; exit 1; }
# The firmware's wall-clock monitors (100 ms SYNC timeout, 1 s watchdog) are widened for the
# test: on a loaded 2-core CI host running other tests beside it, a stall of the emulator
# process is not the emulator gone (those monitors have their own tests: fw_app, RunTest).
# Lockstep keeps the run itself deterministic, so the verdicts are the same as with them.
monitors="--firmware-sync-timeout-ms=2000 --firmware-arg=--watchdog-ms=5000"
if [ "$mode" = userspace ]; then
  # shellcheck disable=SC2086
  "$halemu" run "$worlds/clinical-trial.yaml" --bus userspace --firmware "$firmware" \
    --out "$dir/out" --no-progress $monitors > "$dir/stdout.txt" 2>&1
  rc=$?
else
  # syscalls inside user-mode Linux are ~20x slower: the firmware's wall-clock monitors
  # (SYNC timeout, watchdog) and halemu's wait for the firmware's answer are widened there;
  # lockstep keeps the run itself deterministic
  "$with_vcan" sh -c "sysctl -qw net.core.rmem_max=16777216 2>/dev/null;
    candump -d -r 16777216 -L vcan0 > '$dir/candump.log' & cpid=\$!; sleep 0.5;
    '$halemu' run '$worlds/clinical-trial.yaml' --bus socketcan:vcan0 --firmware '$firmware' \
      --out '$dir/out' --no-progress --firmware-arg=--sync-timeout-ms=20000 \
      --firmware-arg=--watchdog-ms=20000 --answer-timeout-ms 20000 > '$dir/stdout.txt' 2>&1; rc=\$?;
    sleep 0.5; kill \$cpid; wait \$cpid 2>/dev/null; exit \$rc" </dev/null
  rc=$?
  if [ "$rc" -eq 125 ]; then
    if command -v linux.uml >/dev/null 2>&1; then
      fail "user-mode Linux is installed but no vcan0 could be provided"
    fi
    echo "clinical_trial_run_test: no vcan0 and no user-mode Linux: skipped" >&2
    exit 77
  fi
fi
cat "$dir/stdout.txt"
[ "$rc" -eq 0 ] || fail "halemu run exited $rc"
/usr/bin/python3 "$check" "$dir/out/summary.json" > "$dir/fields.txt" || fail "summary.json: $(cat "$dir/fields.txt")"
grep -qx 'pass=true' "$dir/fields.txt" || fail "a verdict failed"
grep -qx "transport=$mode" "$dir/fields.txt" || fail "summary.json does not say $mode"
if [ "$mode" = socketcan ]; then
  # candump's view of the bus against halemu's can.log: per CAN ID at most 2 frames more
  # than logged, no ID halemu did not log, and seen + dropped >= logged in total
  count() { awk '/^\(/ { split($3, f, "#"); n[f[1]]++ } END { for (k in n) print k, n[k] }' "$1" | sort; }
  count "$dir/candump.log" > "$dir/candump.ids"
  count "$dir/out/can.log" > "$dir/halemu.ids"
  [ -s "$dir/candump.ids" ] || fail "candump saw no frame"
  join -a 1 -e 0 -o 0,1.2,2.2 "$dir/candump.ids" "$dir/halemu.ids" | awk '$2 > $3 + 2 { exit 1 }' ||
    fail "candump saw frames halemu did not log: $(paste "$dir/candump.ids" "$dir/halemu.ids" | head -5)"
  seen=$(grep -c '^(' "$dir/candump.log")
  logged=$(grep -c '^(' "$dir/out/can.log")
  dropped=$(sed -n 's/.*(total drops \([0-9]*\)).*/\1/p' "$dir/candump.log" | tail -n 1)
  dropped=${dropped:-0}
  echo "clinical_trial_run_test: candump saw $seen frames, dropped $dropped; halemu logged $logged"
  [ $((seen + dropped)) -ge "$logged" ] ||
    fail "candump saw $seen + dropped $dropped frames, halemu logged $logged"
fi
rm -rf "$dir"
echo "clinical_trial_run_test ($mode): every verdict passed"
