#!/usr/bin/env bash
# `canefollow run --frames` on faulty recordings (docs/capture.md, "Faulty recordings"), with
# canefollow-mcu --pty as the microcontroller. `record` makes a 1.6 s image-mode recording of
# the `walk` scenario (the person is acquired at about 0.55 s) and derives every faulty copy
# from it with cf_fault_recording, all faults at t = 1.0 s; each other mode plays one copy and
# checks the outcome from the output folder (log.csv, capture.json) and the program's stderr:
#   drops         cameras 0 and 1 lose their frames of [1.0, 1.2) s: counted as drops, run goes on
#   frozen-same   camera 1 repeats its last frame, same capture time: repeated, no frame for the
#   frozen-new    ... with fresh capture times         camera health monitor, the run goes on
#   unplug-one    camera 0 gone at 1.0 s: reported ended, the run goes on with the others
#   unplug-all    every camera gone at 1.0 s: following -> stopping (person lost) -> stopped,
#                 wheel commands zero at the last tick, then the run ends
# Usage: run_faults_test.sh MODE CANEFOLLOW CANEFOLLOW_MCU CF_FAULT_RECORDING TMPDIR
set -euo pipefail
mode=$1 cf=$2 mcu=$3 tool=$4 dir=$5
fail() { echo "$mode: $*"; exit 1; }

if [ "$mode" = record ]; then
  rm -rf "$dir" && mkdir -p "$dir"
  "$cf" sim --scenario walk --sensing image --duration 1.6 --quiet --no-figures --no-mcap \
    --out "$dir/sim" --record-frames "$dir/walk.cfframes" >/dev/null
  "$tool" "$dir/walk.cfframes" "$dir/drops.cfframes" drop:0,1:1.0:1.2 >"$dir/drops.counts"
  "$tool" "$dir/walk.cfframes" "$dir/frozen-same.cfframes" freeze-same:1:1.0 >"$dir/frozen-same.counts"
  "$tool" "$dir/walk.cfframes" "$dir/frozen-new.cfframes" freeze-new:1:1.0 >"$dir/frozen-new.counts"
  "$tool" "$dir/walk.cfframes" "$dir/unplug-one.cfframes" unplug:0:1.0 >"$dir/unplug-one.counts"
  "$tool" "$dir/walk.cfframes" "$dir/unplug-all.cfframes" unplug:all:1.0 >"$dir/unplug-all.counts"
  exit 0
fi

rec=$dir/$mode.cfframes
test -s "$rec" || fail "no $rec (the run_faults_record test makes it)"
out=$dir/run_$mode
rm -rf "$out" "$out.pty"
"$mcu" --pty --duration 120 >"$out.pty" 2>"$out.mcu_err" &
mcu_pid=$!
trap 'kill $mcu_pid 2>/dev/null || true' EXIT
for _ in $(seq 50); do [ -s "$out.pty" ] && break; sleep 0.1; done
printf 'base:\n  serial:\n    port: %s\n' "$(head -1 "$out.pty")" >"$out.yaml"
set +e
"$cf" run --config "$out.yaml" --frames "$rec" --out "$out" --no-mcap 2>"$out.err"
status=$?
set -e
[ $status -eq 0 ] || { cat "$out.err"; fail "exit $status"; }
for f in log.csv capture.json; do test -s "$out/$f" || fail "missing $f"; done

# Camera C's field F in capture.json (one object per camera, in order).
cam() { grep -o "{\"camera\": $1,[^}]*}" "$out/capture.json" | grep -o "\"$2\": [^,}]*" | cut -d' ' -f2-; }
# The tool's count K (read, written, repeated) for camera C.
count() { sed -n "s/^camera $1: \([0-9]*\) read, \([0-9]*\) written, \([0-9]*\) repeated$/\1 \2 \3/p" \
  "$dir/$mode.counts" | cut -d' ' -f"$2"; }
# log.csv's safety_state at the last tick before time T (s).
state_at() { awk -F, -v t="$1" 'NR == 1 {for (i = 1; i <= NF; ++i) if ($i == "safety_state") k = i; next}
  $1 < t {s = $k} END {print s}' "$out/log.csv"; }
# The recording's last frame arrives at about 1.6 s: the others carry the run on to there.
goes_on() { [ "$(state_at 1.55)" = following ] || fail "not following at 1.55 s: $(state_at 1.55)"; }
health_no_frame() {
  grep -q "^t = 1\.[4-6][0-9] s: health: camera $1 (cam$1): no frame for 0\.5" "$out.err" \
    || { cat "$out.err"; fail "no health event for camera $1 at 1.5 s"; }
}

case $mode in
  drops)
    for c in 0 1; do
      lost=$(($(count $c 1) - $(count $c 2)))
      # 0.2 s of a 120 Hz camera, less any frame the simulator itself did not deliver.
      [ "$lost" -ge 20 ] || fail "camera $c: only $lost frames left out"
      [ "$(cam $c drops)" -eq "$lost" ] || fail "camera $c: $(cam $c drops) drops, $lost left out"
    done
    for c in 2 3; do [ "$(cam $c drops)" -eq 0 ] || fail "camera $c: $(cam $c drops) drops"; done
    grep -q "^camera 0 (cam0): .* $(cam 0 drops) dropped" "$out.err" || fail "drops not on stderr"
    goes_on
    ;;
  frozen-same | frozen-new)
    # Every frame of camera 1 from 1.0 s on is its last one again: 0.6 s at 120 Hz, 72 frames.
    [ "$(count 1 3)" -ge 65 ] || fail "only $(count 1 3) frames repeated"
    [ "$(cam 1 repeated)" -eq "$(count 1 3)" ] || fail "$(cam 1 repeated) repeated, $(count 1 3) written"
    [ "$(cam 0 repeated)" -eq 0 ] || fail "camera 0: $(cam 0 repeated) repeated"
    grep -q "^camera 1 (cam1): .* $(count 1 3) repeated" "$out.err" || fail "repeats not on stderr"
    health_no_frame 1
    goes_on
    ;;
  unplug-one)
    [ "$(cam 0 ended)" = true ] || fail "camera 0 not ended"
    cam 0 end_reason | grep -q '"the recording has no frames of it after t = 1\.0[0-9] s"' \
      || fail "camera 0's end reason: $(cam 0 end_reason)"
    [ "$(cam 1 end_reason)" = '""' ] || fail "camera 1 ended: $(cam 1 end_reason)"
    grep -q "^camera 0 (cam0): .*; ended: the recording has no frames of it after" "$out.err" \
      || fail "camera 0's end not on stderr"
    health_no_frame 0
    goes_on
    ;;
  unplug-all)
    [ "$(state_at 1.0)" = following ] || fail "not following before the unplug: $(state_at 1.0)"
    grep -q "^t = 1\.0[0-9] s: every camera has ended: the run ends once the robot is at rest" \
      "$out.err" || { cat "$out.err"; fail "no end-of-cameras line"; }
    # The person lost safety.lost_timeout_s (0.5 s) after the last frames, then the brake.
    grep -q "^t = 1\.[4-6][0-9] s: following -> stopping (person lost)" "$out.err" \
      || { cat "$out.err"; fail "no controlled stop"; }
    grep -q "stopping -> stopped (at rest)" "$out.err" || fail "never at rest"
    # The states of the log in order: idle, following, stopping, stopped (and nothing else).
    states=$(awk -F, 'NR == 1 {for (i = 1; i <= NF; ++i) if ($i == "safety_state") k = i; next}
      $k != p {printf "%s ", $k; p = $k}' "$out/log.csv")
    [ "$states" = "idle following stopping stopped " ] || fail "states: $states"
    # The last tick: stopped, every wheel commanded to (numerically) zero.
    awk -F, 'NR == 1 {for (i = 1; i <= NF; ++i) col[$i] = i; next} {last = $0}
      END {split(last, v, ","); for (w = 1; w <= 4; ++w) {x = v[col["cmd_w" w "_radps"]];
        if (x > 1e-6 || x < -1e-6) {print "wheel " w ": " x " rad/s"; exit 1}}}' "$out/log.csv" \
      || fail "wheels not at zero at the end"
    ;;
  *) fail "unknown mode" ;;
esac
echo "ok: $mode"
