#!/usr/bin/env bash
# systemd-analyze verify of the configured unit (docs/install.md): its syntax, directives and
# the program it starts. The unit's ExecStart names the installed path, so the check runs on a
# copy whose ExecStart is the build tree's program. Exit 77 (skipped) when systemd-analyze
# cannot work here.
# Usage: systemd_verify.sh SYSTEMD_ANALYZE UNIT PROGRAM TMP
set -euo pipefail
analyze=$1 unit=$2 program=$3 tmp=$4
rm -rf "$tmp" && mkdir -p "$tmp"
sed "s|^ExecStart=[^ ]*canefollow |ExecStart=$program |" "$unit" >"$tmp/canefollow.service"
grep -q "^ExecStart=$program run " "$tmp/canefollow.service"
# Requires=dev-canefollow-mcu.device names a device no test machine has: verify reports
# nothing for a missing device unit, only for bad syntax, unknown directives and programs.
if ! out=$("$analyze" verify --man=no "$tmp/canefollow.service" 2>&1); then
  echo "$out"
  exit 1
fi
if [ -n "$out" ]; then
  echo "$out"
  echo "systemd_verify: warnings above" >&2
  exit 1
fi
# The checker itself works here: a misspelt key in a copy is reported.
sed 's/^Restart=no/Restartt=no/' "$tmp/canefollow.service" >"$tmp/misspelt.service"
if ! "$analyze" verify --man=no "$tmp/misspelt.service" 2>&1 | grep -q "Unknown key 'Restartt'"; then
  echo "systemd_verify: a misspelt key was not reported: systemd-analyze verify does not work here"
  exit 77
fi
echo "systemd_verify: OK"
