#!/usr/bin/env bash
# The main job: builds what it needs and runs the default simulated following trial
# (paper-path, subject P1, asphalt, improved method), printing the results table and
# where the figures are. Extra arguments go to `canefollow sim`.
# Usage: bash scripts/demo.sh [canefollow sim options]
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs" --target canefollow
exec ./build/release/apps/canefollow/canefollow sim "$@"
