#!/usr/bin/env bash
# `canefollow run` in real time on recorded frames (docs/timing.md): an image-mode trial
# records its four cameras (`sim --sensing image --record-frames`), `canefollow-mcu --pty` is
# the microcontroller, and the run plays the recording through the capture path at its
# recorded times on the steady clock. Prints the loop's accounting and latencies from the
# run's summary.json: ticks, overruns and deadline misses (share of ticks), the frames' age
# from arrival and from capture to the command (p50, p99, max; the arrival's also from 2 s on,
# once the tick aligner has settled) and each stage's p50, p99 and max.
# A benchmark, not a test: the numbers depend on the machine and its load.
# Usage: bench/run_frames_bench.sh [BUILD_DIR] [SECONDS] [extra `run` options...]
#   (defaults: build/release, 5 s); ROBOT_YAML_EXTRA is appended to the robot's configuration,
#   e.g. ROBOT_YAML_EXTRA=$'detector:\n  workers: 2' for two detection workers.
set -euo pipefail
build=${1:-build/release}
seconds=${2:-5}
shift $(($# < 2 ? $# : 2))
cf=$build/apps/canefollow/canefollow
mcu=$build/apps/canefollow-mcu/canefollow-mcu
dir=$(mktemp -d /tmp/cf-run-bench.XXXXXX)
trap 'kill "${mcu_pid:-}" 2>/dev/null || true; rm -rf "$dir"' EXIT
"$cf" sim --sensing image --duration "$seconds" --quiet --no-figures --no-mcap --out "$dir/sim" \
  --record-frames "$dir/walk.cfframes" >/dev/null
"$mcu" --pty --duration $((seconds * 4 + 60)) >"$dir/pty.txt" 2>"$dir/mcu.err" &
mcu_pid=$!
for _ in $(seq 50); do [ -s "$dir/pty.txt" ] && break; sleep 0.1; done
printf 'base:\n  serial:\n    port: %s\n%s\n' "$(head -1 "$dir/pty.txt")" "${ROBOT_YAML_EXTRA:-}" \
  >"$dir/robot.yaml"
"$cf" run --config "$dir/robot.yaml" --frames "$dir/walk.cfframes" --out "$dir/run" --quiet \
  --no-mcap "$@" 2>"$dir/run.err" || { cat "$dir/run.err"; exit 1; }
/usr/bin/python3 - "$dir/run/summary.json" "$dir/run/log.csv" <<'PY'
import csv, json, math, sys
s = json.load(open(sys.argv[1]))
loop, stages = s["loop"], s["timing"]["stages_ms"]
n = max(loop["ticks"], 1)
def q(d): return f'p50 {d["p50"]:.3f}  p99 {d["p99"]:.3f}  max {d["max"]:.3f} ms'
print(f'ticks {loop["ticks"]} over {s["duration_s"]:.2f} s ({loop["ticks"] / max(s["duration_s"], 1e-9):.1f} Hz)')
print(f'overruns {loop["overruns"]} ({100 * loop["overruns"] / n:.2f} %), '
      f'deadline misses {loop["deadline_misses"]} ({100 * loop["deadline_misses"] / n:.2f} %), '
      f'stalls {loop["stalls"]}, max late {loop["max_late_ms"]:.2f} ms')
print(f'arrival to command: {q(loop["arrival_to_command_ms"])}')
print(f'capture to command: {q(loop["capture_to_command_ms"])}')
# After the tick aligner's first windows (from 2 s on): the steady state.
rows = [r for r in csv.DictReader(open(sys.argv[2])) if float(r["t_s"]) >= 2.0]
ages = sorted(1e3 * float(r["arrival_to_command_s"]) for r in rows
              if r["arrival_to_command_s"] != "nan")
if ages:
    rank = lambda p: ages[max(math.ceil(p * len(ages)), 1) - 1]
    print(f'arrival to command from 2 s on: p50 {rank(0.5):.3f}  p99 {rank(0.99):.3f}  '
          f'max {ages[-1]:.3f} ms ({len(ages)} ticks)')
for k, v in stages.items(): print(f'  {k:8s} {q(v)}')
d = s["detection"]
print(f'legs seen: left {d["left_leg_rate"]:.3f}, right {d["right_leg_rate"]:.3f}; '
      f'tracking {d["tracking"]}, full searches {d["full_searches"]}')
PY
