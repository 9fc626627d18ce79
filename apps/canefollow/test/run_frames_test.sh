#!/usr/bin/env bash
# `canefollow run --frames` end to end without cameras: a 10 s image-mode walk records its
# frames (sim --record-frames), canefollow-mcu --pty is the microcontroller, and the run plays
# the recording through the capture path in real time. Checks the accounting, not the speed
# (docs/timing.md): every recorded frame reaches its camera's channel (capture.json frames =
# the recording's), none is undecodable; every tick is on time or counted as an overrun (a
# tick later than a period has overrun=1, and summary.json counts the rows); the loop's
# clock does not drift from the real one (ticks, the slots the overruns dropped and the
# aligner's shifts account for the time from the first tick to the last); the legs are
# detected on about the share of ticks the simulated trial detected them on; wheel commands
# were sent while following; the output folder is complete. The run records the frames it
# played (run --record-frames), and that recording played again (a field session replayed
# offline, detection included) hands over every frame and detects the legs as the first run
# did. A damaged recording is refused (exit 2) naming the file and the offset.
# Usage: run_frames_test.sh CANEFOLLOW CANEFOLLOW_MCU TMPDIR
set -euo pipefail
cf=$1 mcu=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
"$cf" sim --sensing image --scenario walk --duration 10 --quiet --no-figures --no-mcap \
  --out "$dir/sim" --record-frames "$dir/walk.cfframes" >/dev/null
"$mcu" --pty --duration 120 >"$dir/pty.txt" 2>"$dir/mcu.err" &
mcu_pid=$!
trap 'kill $mcu_pid 2>/dev/null || true' EXIT
for _ in $(seq 50); do [ -s "$dir/pty.txt" ] && break; sleep 0.1; done
pty=$(head -1 "$dir/pty.txt")
printf 'base:\n  serial:\n    port: %s\n' "$pty" >"$dir/robot.yaml"
"$cf" run --config "$dir/robot.yaml" --frames "$dir/walk.cfframes" --out "$dir/run" --quiet \
  --no-mcap --record-frames "$dir/run.cfframes" 2>"$dir/run.err"
for f in config.yaml log.csv detections.csv timing.csv capture.json summary.json \
  camera_info/cam0.yaml camera_info/cam3.yaml; do
  test -s "$dir/run/$f" || { echo "missing $f"; exit 1; }
done
# 10 s of 4 cameras at 120 Hz, less the simulator's dropped frames: at least 4700 frames.
count_frames() { grep -o '"frames": [0-9]*' "$1" | awk '{s += $2} END {print s}'; }
frames=$(count_frames "$dir/run/capture.json")
[ "$frames" -ge 4700 ] || { echo "only $frames frames played"; cat "$dir/run/capture.json"; exit 1; }
/usr/bin/python3 - "$dir/sim" "$dir/run" <<'PY'
import csv, json, math, sys
sim, run = sys.argv[1], sys.argv[2]
cfg_rate_hz = 120.0  # the default configuration's rate_hz
dt = 1.0 / cfg_rate_hz
rows = list(csv.DictReader(open(f"{run}/log.csv")))
s = json.load(open(f"{run}/summary.json"))
loop = s["loop"]
def fail(msg):
    print(msg); sys.exit(1)
if loop["ticks"] != len(rows): fail(f"summary ticks {loop['ticks']} != log rows {len(rows)}")
# On time or counted: a tick late by more than a period is an overrun, and only such ticks.
for r in rows:
    late, over = float(r["late_s"]), r["overrun"] == "1"
    if over != (late > dt): fail(f"t {r['t_s']}: late {late:.6f} s, overrun {r['overrun']}")
    if over and r["deadline_miss"] != "1": fail(f"t {r['t_s']}: an overrun is a deadline miss")
overruns = sum(r["overrun"] == "1" for r in rows)
if overruns != loop["overruns"]: fail(f"overrun rows {overruns} != summary {loop['overruns']}")
misses = sum(r["deadline_miss"] == "1" for r in rows)
if misses != loop["deadline_misses"]: fail(f"deadline rows {misses} != summary")
# No drift: the schedule advances one period a tick; an overrun drops floor(late / dt) slots;
# the tick aligner shifts the phase by 0.3 periods at most once a second. So the span from
# the first tick's scheduled time to the last's is (ticks - 1 + dropped) periods, plus at
# most 0.3 periods per second of shifts.
t = [float(r["t_s"]) for r in rows]
dropped = sum(math.floor(float(r["late_s"]) / dt) for r in rows if r["overrun"] == "1")
# (Scheduled times: each tick's time less its lateness; 1e-3 periods for the log's 9 digits.)
slots = ((t[-1] - float(rows[-1]["late_s"])) - (t[0] - float(rows[0]["late_s"]))) / dt
expected = len(rows) - 1 + dropped
shift_budget = 0.3 * (t[-1] - t[0] + 1.0) + 1e-3
if not (expected - 1e-3 <= slots <= expected + shift_budget):
    fail(f"drift: {slots:.2f} periods elapsed for {len(rows)} ticks and {dropped} dropped slots")
# Each tick waits for no catch-up: consecutive ticks are never closer than a period, less the
# lateness of the earlier one.
for a, b, r in zip(t, t[1:], rows):
    if b - a < dt - float(r["late_s"]) - 1e-6: fail(f"a burst at t {a}: {b - a:.6f} s")
# The legs: the run's detector sees the recording's (JPEG) frames the simulated trial saw
# raw; over as many ticks as the trial had (the run goes on without frames until the robot
# is at rest), each leg's share of ticks within 0.15 of the trial's.
simsum = json.load(open(f"{sim}/summary.json"))
n = min(simsum["detection"]["frames"], len(rows))
for leg, col in (("left_leg_rate", "left_tags"), ("right_leg_rate", "right_tags")):
    a = sum(float(r[col]) > 0 for r in rows[:n]) / n
    b = simsum["detection"][leg]
    if abs(a - b) > 0.15: fail(f"{leg}: run {a:.3f}, simulated trial {b:.3f}")
# Wheel commands while following.
moving = [r for r in rows if r["safety_state"] == "following"
          and any(abs(float(r[f"cmd_w{i}_radps"])) > 0.1 for i in range(1, 5))]
if len(moving) < 60: fail(f"only {len(moving)} ticks following with wheel commands")
print(f"accounting ok: {len(rows)} ticks, {overruns} overruns, {dropped} dropped slots, "
      f"{misses} deadline misses, arrival to command p99 {loop['arrival_to_command_ms']['p99']} ms")
PY
! grep -q '"undecodable": [1-9]' "$dir/run/capture.json" || { echo "undecodable frames"; exit 1; }
# The run's own recording, played again: every frame it handed over is in it, and the legs
# are detected on the first run's share of ticks (within 0.05: the ticks fall differently on
# the frames' times, the images are the same bytes).
"$cf" run --config "$dir/robot.yaml" --frames "$dir/run.cfframes" --out "$dir/replay" --quiet \
  --no-mcap 2>"$dir/replay.err"
replayed=$(count_frames "$dir/replay/capture.json")
[ "$replayed" -eq "$frames" ] || { echo "recorded $replayed of $frames frames"; exit 1; }
/usr/bin/python3 - "$dir/run" "$dir/replay" <<'PY'
import csv, sys
rates = []
for d in sys.argv[1:]:
    rows = list(csv.DictReader(open(f"{d}/log.csv")))
    n = min(len(rows), 1200)  # the 10 s of frames, not the stop after them
    rates.append([sum(float(r[c]) > 0 for r in rows[:n]) / n for c in ("left_tags", "right_tags")])
for leg, a, b in zip(("left", "right"), *rates):
    if abs(a - b) > 0.05: print(f"{leg} leg: run {a:.3f}, replay {b:.3f}"); sys.exit(1)
print(f"replay ok: legs on {rates[1][0]:.3f} / {rates[1][1]:.3f} of ticks (run {rates[0][0]:.3f} / {rates[0][1]:.3f})")
PY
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
