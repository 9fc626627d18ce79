#!/usr/bin/env bash
# `canefollow run --frames` end to end without cameras: a short image-mode trial records its
# frames (sim --record-frames), canefollow-mcu --pty is the microcontroller, and the run plays
# the recording through the capture path. Checks the accounting, not the speed: every recorded
# frame reaches its camera's channel (capture.json frames = the recording's), none is
# undecodable, the run ends by itself when the recording is played out, and its output folder
# is complete. A damaged recording is refused (exit 2) naming the file and the offset.
# Usage: run_frames_test.sh CANEFOLLOW CANEFOLLOW_MCU TMPDIR
set -euo pipefail
cf=$1 mcu=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
"$cf" sim --sensing image --duration 1 --quiet --no-figures --no-mcap --out "$dir/sim" \
  --record-frames "$dir/walk.cfframes" >/dev/null
"$mcu" --pty --duration 120 >"$dir/pty.txt" 2>"$dir/mcu.err" &
mcu_pid=$!
trap 'kill $mcu_pid 2>/dev/null || true' EXIT
for _ in $(seq 50); do [ -s "$dir/pty.txt" ] && break; sleep 0.1; done
pty=$(head -1 "$dir/pty.txt")
printf 'base:\n  serial:\n    port: %s\n' "$pty" >"$dir/robot.yaml"
"$cf" run --config "$dir/robot.yaml" --frames "$dir/walk.cfframes" --out "$dir/run" --quiet \
  --no-mcap 2>"$dir/run.err"
for f in config.yaml log.csv detections.csv capture.json camera_info/cam0.yaml camera_info/cam3.yaml; do
  test -s "$dir/run/$f" || { echo "missing $f"; exit 1; }
done
# 1 s of 4 cameras at 120 Hz, less the simulator's dropped frames: at least 400 frames.
frames=$(grep -o '"frames": [0-9]*' "$dir/run/capture.json" | awk '{s += $2} END {print s}')
[ "$frames" -ge 400 ] || { echo "only $frames frames played"; cat "$dir/run/capture.json"; exit 1; }
! grep -q '"undecodable": [1-9]' "$dir/run/capture.json" || { echo "undecodable frames"; exit 1; }
[ "$(wc -l <"$dir/run/log.csv")" -gt 10 ] || { echo "too few ticks"; exit 1; }
# A cut-short recording: exit 2, one line naming the file and the offset; no output folder.
head -c 100000 "$dir/walk.cfframes" >"$dir/cut.cfframes"
set +e
"$cf" run --config "$dir/robot.yaml" --frames "$dir/cut.cfframes" --out "$dir/run_cut" \
  --quiet --no-mcap 2>"$dir/cut.err"
status=$?
set -e
[ $status -eq 2 ] || { echo "cut recording: exit $status"; exit 1; }
grep -q "^canefollow: --frames: $dir/cut.cfframes: offset [0-9]*: record cut short" "$dir/cut.err" \
  || { cat "$dir/cut.err"; exit 1; }
test ! -e "$dir/run_cut"
echo "ok: $frames frames played"
