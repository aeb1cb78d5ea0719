#!/bin/sh
# SPDX-License-Identifier: MIT
# The bus goes away and comes back (issue 9): a lockstep `halemu run` with hal-firmware over
# SocketCAN vcan0 (natively as root, or inside user-mode Linux through tools/with-vcan); once
# the run is under way `ip link set vcan0 down`, 1 s later `ip link set vcan0 up`, and
# candump records what is on the bus once it is back. Checked (bus_down_check.py): both
# sides report the loss (halemu's failure and bus_lost event name the interface down; the
# firmware exits 3 naming it), halemu sees the bus come back (bus_back) and keeps the world
# going, no torque command is heard after the loss (neither in can.log nor by candump: no
# motion resumes without a restart), the run fails, and every output is complete and valid.
# Usage: run_bus_down_test.sh HALEMU FIRMWARE SUMMARY_CHECK BUS_DOWN_CHECK RUN_WITH_VCAN [MODE]
# (RUN_WITH_VCAN: tests/bridge/run_with_vcan.sh). MODE "resuming": FIRMWARE is the stand-in
# controller told to carry on through the loss with the knees enabled (the wrong behaviour):
# the check is then that halemu catches the torque commanded after the return. Exit 77 (skip) only where no vcan0 can be had and
# user-mode Linux is not installed, or vcan0 cannot be taken down (not root).
set -u
halemu=$1 firmware=$2 check=$3 bus_check=$4 run_with_vcan=$5 mode=${6:-firmware}
# hal-firmware: a SYNC timeout well beyond a stall of user-mode Linux on a busy machine, so
# that what it sees is the bus going away, not a slow emulator (its receive reports the
# interface down at once, whatever this timeout)
env_of_controller="" check_flag="" run_args="--firmware-sync-timeout-ms 3000"
if [ "$mode" = resuming ]; then
  run_args=""
  env_of_controller="HALEMU_FAKE_RESUME_AFTER_BUS_LOSS=1 HALEMU_FAKE_KNEE_NM=-5 HALEMU_FAKE_LOSS_MS=60000"
  check_flag=--resuming
fi
dir=$(mktemp -d /tmp/halemu-bus-down-XXXXXX) || exit 1
cat > "$dir/seated.yaml" <<'YAML'
name: bus-down
duration_s: 30
seed: 5
start: {posture: seated, settle_s: 0.5}
pass: {no_fall: true}
YAML
# what runs where vcan0 is (root in user-mode Linux): the run, the outage, candump
cat > "$dir/inside.sh" <<EOF
#!/bin/sh
env $env_of_controller '$halemu' run '$dir/seated.yaml' --bus socketcan:vcan0 --out '$dir/out' --firmware '$firmware' \
  --no-progress $run_args > '$dir/halemu.stdout' 2> '$dir/halemu.stderr' &
pid=\$!
# under way: the trace has been flushed once (every 250 periods)
n=0
while [ ! -s '$dir/out/trace.csv.part' ] && kill -0 \$pid 2>/dev/null && [ \$n -lt 600 ]; do
  sleep 0.1; n=\$((n + 1))
done
if ! ip link set vcan0 down; then kill -INT \$pid; wait \$pid; exit 77; fi
sleep 1
ip link set vcan0 up || exit 1
candump -L vcan0 > '$dir/after.log' &
dump=\$!
wait \$pid
echo \$? > '$dir/halemu.rc'
kill \$dump
wait \$dump 2>/dev/null
exit 0
EOF
chmod +x "$dir/inside.sh"
"$run_with_vcan" "$dir/inside.sh"
rc=$?
if [ "$rc" -eq 77 ]; then
  echo "run_bus_down_test: no vcan0 here, or it cannot be taken down (not root): skipped" >&2
  exit 77
fi
[ "$rc" -eq 0 ] || { echo "run_bus_down_test: the run inside with-vcan failed ($rc)" >&2; exit 1; }
/usr/bin/python3 "$check" "$dir/out/summary.json" > "$dir/fields.txt" ||
  { echo "run_bus_down_test: summary.json: $(cat "$dir/fields.txt")" >&2; exit 1; }
if ! /usr/bin/python3 "$bus_check" "$dir" $check_flag; then
  echo "--- halemu stderr" >&2; cat "$dir/halemu.stderr" >&2
  echo "--- firmware.stderr" >&2; tail -5 "$dir/out/firmware.stderr" >&2
  exit 1
fi
rm -rf "$dir"
