#!/bin/sh
# SPDX-License-Identifier: MIT
# `halemu run` over SocketCAN: a short lockstep run on a real vcan0 (natively, or inside
# user-mode Linux through tools/with-vcan) against the stand-in controller, then the same run
# on the userspace bus: the summary says socketcan, and trace.csv and can.log (interface
# name aside) are the same byte for byte - the result does not depend on the transport.
# Usage: run_socketcan_test.sh HALEMU FAKE_CONTROLLER SUMMARY_CHECK WITH_VCAN
# Exit 77 (skip) only where no vcan0 can be had and user-mode Linux is not installed.
set -u
halemu=$1 fake=$2 check=$3 with_vcan=$4
dir=$(mktemp -d /tmp/halemu-run-can-XXXXXX) || exit 1
cat > "$dir/tiny.yaml" <<'YAML'
name: run-socketcan
duration_s: 0.1
seed: 5
start: {posture: seated, settle_s: 0.05}
pass: {no_fall: true}
YAML
# user-mode Linux is slow: the stand-in's emulator-loss timeout is widened there, and
# halemu's wait for its answer (2 s by default: a loaded machine stalls the guest longer)
HALEMU_FAKE_LOSS_MS=5000 "$with_vcan" sh -c "'$halemu' run '$dir/tiny.yaml' --bus socketcan:vcan0 --out '$dir/can' \
  --firmware '$fake' --no-progress --answer-timeout-ms 20000" </dev/null
rc=$?
if [ "$rc" -eq 125 ]; then
  if command -v linux.uml >/dev/null 2>&1; then
    echo "run_socketcan_test: user-mode Linux is installed but no vcan0 could be provided" >&2
    exit 1
  fi
  echo "run_socketcan_test: no vcan0 and no user-mode Linux: skipped" >&2
  exit 77
fi
fail() { echo "run_socketcan_test: $*" >&2; exit 1; }
[ "$rc" -eq 0 ] || fail "halemu run over socketcan:vcan0 exited $rc"
/usr/bin/python3 "$check" "$dir/can/summary.json" > "$dir/fields.txt" || fail "summary.json: $(cat "$dir/fields.txt")"
grep -qx 'transport=socketcan' "$dir/fields.txt" || fail "summary.json does not say socketcan"
grep -qx 'pass=true' "$dir/fields.txt" || fail "the run did not pass"
# the same run on the userspace bus
"$halemu" run "$dir/tiny.yaml" --bus userspace --out "$dir/us" --firmware "$fake" --no-progress \
  >/dev/null || fail "halemu run over the userspace bus failed"
cmp "$dir/can/trace.csv" "$dir/us/trace.csv" || fail "trace.csv differs between transports"
sed 's/) vcan0 /) userspace /' "$dir/can/can.log" | cmp - "$dir/us/can.log" \
  || fail "can.log differs between transports"
rm -rf "$dir"
echo "run_socketcan_test: socketcan:vcan0 and userspace runs agree byte for byte"
