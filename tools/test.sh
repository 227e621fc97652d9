#!/usr/bin/env bash
# The README's test command: install what is missing, configure with warnings as errors, build, run every test.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
./tools/build.sh
ctest --preset ci -j "$(nproc 2>/dev/null || echo 2)"
