#!/usr/bin/env bash
# Builds the project (release preset) and runs the whole test suite through CTest.
# Installs the Debian packages it needs first (as root). Usage: bash scripts/test.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset release >/dev/null
cmake --build --preset release -j "$jobs"
ctest --preset release -j "$jobs"
