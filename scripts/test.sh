#!/usr/bin/env bash
# Builds the project and runs the whole test suite through CTest: the release preset (every
# test), then the debug preset (assertions on, -O1) with AddressSanitizer and
# UndefinedBehaviorSanitizer (the libraries', backends' and loop's unit tests: no programs, so
# none of the end-to-end, slow and Python ones),
# then the fuzz preset (clang and libFuzzer: a smoke run of each harness of fuzz/,
# docs/fuzzing.md). Installs the Debian packages it needs first (as root).
# Usage: bash scripts/test.sh   (CANEFOLLOW_SKIP_SANITIZERS=1 skips the second stage,
# CANEFOLLOW_SKIP_FUZZ=1 the third).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release -j "$jobs"
if [ "${CANEFOLLOW_SKIP_SANITIZERS:-0}" != "1" ]; then
  cmake --preset debug >/dev/null
  cmake --build --preset debug -j "$jobs"
  ctest --preset debug -j "$jobs" -LE "slow|e2e|python|format"
fi
if [ "${CANEFOLLOW_SKIP_FUZZ:-0}" != "1" ]; then
  cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz -j "$jobs"
  ctest --preset fuzz -j "$jobs"
fi
