#!/usr/bin/env bash
# `cmake --install` of the build tree into a fresh prefix, then a consumer project built
# against it (find_package(canefollow) via CMAKE_PREFIX_PATH) and run, then the installed
# program run with the data it finds under PREFIX/share/canefollow (docs/install.md).
# Usage: install_test.sh CMAKE BUILD_DIR CONSUMER_SRC TMP GENERATOR CXX
set -euo pipefail
cmake=$1 build=$2 consumer=$3 tmp=$4 generator=$5 cxx=$6
prefix=$tmp/prefix
rm -rf "$tmp" && mkdir -p "$tmp"
fail() { echo "install_test: $*" >&2; exit 1; }

"$cmake" --install "$build" --prefix "$prefix" >"$tmp/install.log"
libdir=$(sed -n 's/^CMAKE_INSTALL_LIBDIR:PATH=//p' "$build/CMakeCache.txt")
for f in bin/canefollow bin/canefollow-mcu \
         "$libdir/libcanefollow_geometry.a" "$libdir/libcanefollow_runtime.a" \
         "$libdir/cmake/canefollow/canefollowConfig.cmake" \
         "$libdir/cmake/canefollow/canefollowConfigVersion.cmake" \
         "$libdir/cmake/canefollow/canefollowTargets.cmake" \
         include/canefollow/kinematics/mecanum.hpp include/canefollow/backends/seam.hpp \
         share/canefollow/scenarios/paper-path.yaml share/canefollow/config/paper-calibrated.yaml \
         share/canefollow/tools/plot_trial.py share/canefollow/tools/analyze_experiment.py \
         lib/systemd/system/canefollow.service share/doc/canefollow/examples/70-canefollow.rules; do
  [ -e "$prefix/$f" ] || fail "missing $prefix/$f"
done
# No test program, benchmark or build-only tool is installed.
extra=$(find "$prefix/bin" -type f ! -name canefollow ! -name canefollow-mcu)
[ -z "$extra" ] || fail "unexpected programs installed: $extra"

# The consumer: one file, two libraries, hand-computed values (consumer/main.cpp).
"$cmake" -S "$consumer" -B "$tmp/consumer" -G "$generator" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" -DCMAKE_PREFIX_PATH="$prefix" >"$tmp/consumer-configure.log" ||
  { cat "$tmp/consumer-configure.log"; fail "consumer: configure failed"; }
"$cmake" --build "$tmp/consumer" >"$tmp/consumer-build.log" ||
  { cat "$tmp/consumer-build.log"; fail "consumer: build failed"; }
"$tmp/consumer/consumer"
# A version the package does not satisfy is refused (SameMinorVersion: 0.1 only).
mkdir -p "$tmp/consumer-v9"
sed 's/find_package(canefollow 0.1 /find_package(canefollow 9.0 /' "$consumer/CMakeLists.txt" \
  >"$tmp/consumer-v9/CMakeLists.txt"
cp "$consumer/main.cpp" "$tmp/consumer-v9/"
if "$cmake" -S "$tmp/consumer-v9" -B "$tmp/consumer-v9/build" -G "$generator" \
     -DCMAKE_PREFIX_PATH="$prefix" >"$tmp/consumer-v9.log" 2>&1; then
  fail "find_package(canefollow 9.0) was satisfied by the installed package"
fi
grep -q 'canefollowConfig.cmake, version: ' "$tmp/consumer-v9.log" ||
  fail "find_package(canefollow 9.0): no version mismatch reported"

# The installed program finds its data under PREFIX/share/canefollow, from anywhere: a damaged
# installed scenario is refused naming its installed path; restored, the trial runs.
scen=$prefix/share/canefollow/scenarios/straight.yaml
cp "$scen" "$tmp/straight.yaml" && echo 'not: [valid' >"$scen"
if (cd "$tmp" && "$prefix/bin/canefollow" sim --scenario straight --duration 1 --quiet \
      --no-figures --no-mcap --out "$tmp/bad" >"$tmp/bad.log" 2>&1); then
  fail "the installed program ran a damaged installed scenario"
fi
grep -qF "scenario $scen:" "$tmp/bad.log" || { cat "$tmp/bad.log"; fail "not read from $scen"; }
cp "$tmp/straight.yaml" "$scen"
(cd "$tmp" && "$prefix/bin/canefollow" sim --scenario straight --duration 1 --quiet \
   --no-figures --no-mcap --out "$tmp/trial" >"$tmp/trial.log") ||
  { cat "$tmp/trial.log"; fail "installed canefollow sim failed"; }
[ -s "$tmp/trial/log.csv" ] || fail "installed canefollow sim wrote no log.csv"
echo "install_test: OK ($prefix)"
