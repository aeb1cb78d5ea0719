#!/bin/sh
# SPDX-License-Identifier: MIT
# tools/with-vcan: can-utils see each other on vcan0 inside, CMD's exit code and output come
# back out, and it works with stdin closed. Run through run_with_vcan.sh semantics by hand.
set -u
here=$(dirname "$0")
wv="$here/../../tools/with-vcan"
out=$(mktemp)
# candump must see cansend's frame; cansend repeats until candump (-n 1) has one
"$wv" sh -c 'candump -n 1 vcan0 & p=$!
  i=0; while kill -0 $p 2>/dev/null && [ $i -lt 100 ]; do
    cansend vcan0 123#DEADBEEF; sleep 0.1; i=$((i+1)); done
  wait $p; echo "fd mtu: $(cat /sys/class/net/vcan0/mtu)"; echo to-stderr >&2; exit 3' \
  <&- >"$out" 2>"$out.err"
rc=$?
if [ "$rc" -eq 125 ]; then
  cat "$out.err" >&2
  rm -f "$out" "$out.err"
  if command -v linux.uml >/dev/null 2>&1; then exit 1; fi
  exit 77
fi
status=0
grep -q "vcan0  123   \[4\]  DE AD BE EF" "$out" || { echo "candump did not show the frame"; status=1; }
grep -q "fd mtu: 72" "$out" || { echo "vcan0 is not FD-capable (mtu 72)"; status=1; }
grep -q "to-stderr" "$out.err" || { echo "CMD's stderr was lost"; status=1; }
[ "$rc" -eq 3 ] || { echo "exit code $rc, expected CMD's 3"; status=1; }
cat "$out"
rm -f "$out" "$out.err"
# a UML that cannot boot: with-vcan says so with 125, and the CTest wrapper turns that into
# a failure (not a skip) where user-mode Linux is installed
WITH_VCAN_FORCE_UML=1 WITH_VCAN_UML=/bin/false "$wv" true 2>/dev/null
rc=$?
[ "$rc" -eq 125 ] || { echo "broken UML: with-vcan exit $rc, expected 125"; status=1; }
WITH_VCAN_FORCE_UML=1 WITH_VCAN_UML=/bin/false "$here/run_with_vcan.sh" true 2>/dev/null
rc=$?
want=77
if command -v linux.uml >/dev/null 2>&1; then want=1; fi
[ "$rc" -eq "$want" ] || { echo "broken UML: run_with_vcan.sh exit $rc, expected $want"; status=1; }
exit $status
