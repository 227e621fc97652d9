#!/usr/bin/env bash
# Installs what is missing, configures the one build tree of the README's two commands
# (preset ci: build/ci, -O2, warnings are errors) and builds the given targets (default: all).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
./tools/deps.sh
# A tree configured by another generator cannot be reconfigured (build/ci used Unix Makefiles
# before the presets chose Ninja): start it afresh.
if [ -f build/ci/CMakeCache.txt ] && ! grep -qx 'CMAKE_GENERATOR:INTERNAL=Ninja' build/ci/CMakeCache.txt; then
  rm -rf build/ci
fi
cmake --preset ci >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build --preset ci -j "$(nproc 2>/dev/null || echo 2)" "${targets[@]}"
