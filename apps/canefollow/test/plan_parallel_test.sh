#!/bin/bash
# `canefollow experiment NAME --plan`, run by GNU parallel (Debian's `parallel`), then
# `--collect`, against the same experiment run in process (docs/experiments.md): results.csv
# identical but for its one timing column, realtime_factor; analysis.json identical but for
# the real-time factors and the path of the file it read. Then a collect that misses one
# summary.json and finds another cut short: exit 1 naming both files, every other trial's rows
# kept. Then bad input: exit 2 with one line naming the option and the value.
# Usage: plan_parallel_test.sh CANEFOLLOW TMPDIR
set -u
bin=$1
tmp=$2
rm -rf "$tmp" && mkdir -p "$tmp" && cd "$tmp" || exit 1
fail() { echo "FAIL: $*" >&2; exit 1; }
command -v parallel >/dev/null || fail "GNU parallel is not installed (scripts/setup.sh installs it)"

# The files compared after the timing columns are taken out (compare.py A B).
cat >compare.py <<'PY'
import csv, json, sys
a, b = sys.argv[1], sys.argv[2]
def table(d):
    rows = list(csv.reader(open(d + "/results.csv")))
    i = rows[0].index("realtime_factor")  # the timing column: simulated s per wall s
    return [r[:i] + r[i + 1:] for r in rows]
def strip(x):
    if isinstance(x, dict):
        return {k: strip(v) for k, v in x.items() if k != "source" and "realtime_factor" not in k}
    return [strip(v) for v in x] if isinstance(x, list) else x
ta, tb = table(a), table(b)
if len(ta) < 2 or ta != tb:
    bad = next((i for i, (x, y) in enumerate(zip(ta, tb)) if x != y), min(len(ta), len(tb)))
    sys.exit(f"results.csv: {len(ta)} and {len(tb)} lines, first difference at line {bad + 1}")
ja, jb = (strip(json.load(open(d + "/analysis.json"))) for d in (a, b))
if ja != jb:
    sys.exit("analysis.json differs beyond its real-time factors")
print(f"{a} and {b}: {len(ta) - 1} rows identical but for realtime_factor; same analysis")
PY

# One experiment: in process (2 threads), then planned, run by parallel and collected.
check() {
  name=$1
  shift
  "$bin" experiment "$name" "$@" --jobs 2 --no-figures --quiet --out "$name-inproc" \
    >"$name-inproc.txt" 2>&1 || fail "in-process $name: $(tail -3 "$name-inproc.txt")"
  "$bin" experiment "$name" "$@" --quiet --plan --out "$name-plan" >"$name-plan.txt" ||
    fail "$name --plan"
  parallel -j2 --will-cite --joblog "$name-joblog.txt" <"$name-plan.txt" >/dev/null ||
    fail "parallel over $name's plan (joblog: $tmp/$name-joblog.txt)"
  "$bin" experiment "$name" "$@" --no-figures --quiet --collect "$name-plan" \
    >"$name-collect.txt" 2>&1 || fail "$name --collect: $(tail -3 "$name-collect.txt")"
  /usr/bin/python3 compare.py "$name-inproc" "$name-plan" || fail "$name: plan+collect differs"
}

# exp1: 6 subjects x 2 grounds x 1 trial x 2 methods (the calibrated paper baseline with its
# file given, and the improved method), 2 s each.
base="$(dirname "$(readlink -f "$0")")/../../../config/paper-calibrated.yaml"
check exp1 --trials 1 --duration 2 --methods paper-calibrated,improved --baseline-file "$base"
test "$(wc -l <exp1-plan.txt)" -eq 24 || fail "exp1: $(wc -l <exp1-plan.txt) planned lines, not 24"
grep -q -- "--baseline-file" exp1-plan.txt || fail "exp1: the plan does not pass --baseline-file"
# exp2: P1, P3, P6 x their 7 Table I speeds (sim --speed), the improved method, 1 s each.
check exp2 --duration 1 --methods improved
test "$(grep -c -- '--speed ' exp2-plan.txt)" -eq 21 || fail "exp2: not every line has --speed"

# Nothing measured lost: one summary.json missing, one cut short; the other 22 trials' rows
# (13 per trial in this 2 s paper-path run: 3 kinds x (overall + 3 segments) + estimation)
# are kept, and both files are named.
cp -r exp1-plan damaged
rm damaged/P1-asphalt-1-improved-paper-path/summary.json
f=damaged/P2-brick-1-paper-calibrated-paper-path/summary.json
head -c 200 "$f" >"$f.cut" && mv "$f.cut" "$f"
"$bin" experiment exp1 --trials 1 --duration 2 --methods paper-calibrated,improved \
  --no-figures --quiet --collect damaged >damaged.txt 2>&1
rc=$?
test $rc -eq 1 || fail "collect over damaged summaries: exit $rc, not 1"
grep -q "2 of 24 trials have no usable summary.json" damaged.txt || fail "no count: $(cat damaged.txt)"
grep -q "damaged/P1-asphalt-1-improved-paper-path/summary.json: missing" damaged.txt ||
  fail "the missing summary is not named"
grep -q "damaged/P2-brick-1-paper-calibrated-paper-path/summary.json: not JSON" damaged.txt ||
  fail "the damaged summary is not named"
rows=$(($(wc -l <damaged/results.csv) - 1))
all=$(($(wc -l <exp1-plan/results.csv) - 1))
test $((all - rows)) -eq $((2 * all / 24)) || fail "damaged: $rows rows of $all kept"

# Bad input: exit 2, one line naming the option, the value and the allowed range.
bad() {
  expect=$1
  shift
  "$bin" "$@" >bad.out 2>bad.err
  rc=$?
  test $rc -eq 2 || fail "'$*': exit $rc, not 2"
  test "$(wc -l <bad.err)" -eq 1 || fail "'$*': $(wc -l <bad.err) lines on stderr"
  grep -qF -- "$expect" bad.err || fail "'$*': '$(cat bad.err)' lacks '$expect'"
}
bad "--speed: '0' is not allowed; allowed: a walking speed in (0, 2.5] m/s" sim --speed 0
bad "'2.6' is not allowed; allowed: a walking speed in (0, 2.5] m/s" sim --speed 2.6
bad "'fast' is not allowed" sim --speed fast
bad "--baseline-file: 'x.yaml' needs --method paper-calibrated" sim --baseline-file x.yaml --method paper
bad "--out: missing; --plan needs" experiment exp1 --plan
bad "--collect: 'nowhere' is not a folder" experiment exp1 --collect nowhere
bad "--program: 'canefollow' is allowed with --plan only" experiment exp1 --program canefollow
echo "plan + parallel + collect: OK"
