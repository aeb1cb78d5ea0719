#!/bin/sh
# SPDX-License-Identifier: MIT
# CTest wrapper: runs "$@" through tools/with-vcan. When no vcan0 can be provided (with-vcan
# exits 125): a failure where user-mode Linux is installed (it should have worked), a skip
# (exit 77) on a machine without it.
here=$(dirname "$0")
"$here/../../tools/with-vcan" "$@" </dev/null
rc=$?
if [ "$rc" -eq 125 ]; then
  if command -v linux.uml >/dev/null 2>&1; then
    echo "run_with_vcan: user-mode Linux is installed but with-vcan could not provide vcan0" >&2
    exit 1
  fi
  echo "run_with_vcan: no vcan0 and no user-mode Linux: skipped" >&2
  exit 77
fi
exit "$rc"
