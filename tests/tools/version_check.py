#!/usr/bin/env python3
# SPDX-License-Identifier: MIT
"""`--version` on every binary (issue 24, "Conventions"): each prints the project version
(CMake's PROJECT_VERSION, given here independently) on stdout, exits 0 and writes nothing
on stderr; `hal-firmware --version` also needs no --can.
usage: version_check.py VERSION BINARY...
"""
import subprocess
import sys

version, binaries = sys.argv[1], sys.argv[2:]
failures = []
for binary in binaries:
    r = subprocess.run([binary, "--version"], capture_output=True, text=True, timeout=10)
    if r.returncode != 0:
        failures.append(f"{binary} --version: exit {r.returncode} ({r.stderr.strip()})")
    elif r.stdout.strip() != version:
        failures.append(f"{binary} --version: printed {r.stdout.strip()!r}, expected {version!r}")
    elif r.stderr:
        failures.append(f"{binary} --version: wrote on stderr {r.stderr.strip()!r}")
for f in failures:
    print(f, file=sys.stderr)
print(f"{len(binaries) - len(failures)}/{len(binaries)} binaries print {version}")
sys.exit(1 if failures else 0)
