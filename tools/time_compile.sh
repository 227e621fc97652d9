#!/usr/bin/env bash
# A compiler (and linker) launcher that records the CPU time of every command it runs: one line
# "cpu_s wall_s start_s output" per compile or link, appended to $AMCGEN_TIME_LOG (default
# build-times.log in the current directory). cpu_s is user + sys of the compiler and its children,
# the number to compare on a busy machine; wall_s includes waiting for a core. Usage:
#   cmake --preset ci -DCMAKE_CXX_COMPILER_LAUNCHER=$PWD/tools/time_compile.sh \
#     -DCMAKE_CXX_LINKER_LAUNCHER=$PWD/tools/time_compile.sh
#   AMCGEN_TIME_LOG=$PWD/build-times.log cmake --build --preset ci -j2
#   sort -rn build-times.log | head
set -uo pipefail
log=${AMCGEN_TIME_LOG:-$PWD/build-times.log}
out=?
prev=
for a in "$@"; do
  [ "$prev" = -o ] && out=$a
  prev=$a
done
t0=$(date +%s.%N)
"$@"
rc=$?
t1=$(date +%s.%N)
# `times` prints the shell's own user and sys time, then its children's ("0m1.234s 0m0.056s"); it
# must run in this shell (not in a $(...) subshell), so it writes to a file.
times >"$log.$$"
awk -v a="$t0" -v b="$t1" -v o="$out" 'END { c = 0; for (i = 1; i <= 2; i++) { split($i, p, "m"); c += p[1] * 60 + p[2] }
  printf "%.2f %.2f %.2f %s\n", c, b - a, a, o }' "$log.$$" >>"$log"
rm -f "$log.$$"
exit $rc
