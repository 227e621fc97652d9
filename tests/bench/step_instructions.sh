#!/usr/bin/env bash
# Instructions per control period (issue 10, Performance), counted by valgrind's callgrind (repeatable
# whatever the machine's load): the generated amc_step() of each numeric type's host build (-O2, the
# package's flags) against the reference implementation (control/: CompositeController::step, the build's
# own -O2), both stepping the same recorded flight (test/vectors/flight-adaptive-impedance.bin: the
# adaptive loop and the impedance arm), and against the floor, the step's operation count (manifest
# "operations": one instruction per multiply-add, division, square root, comparison or select).
#   tests/bench/step_instructions.sh BUILD_DIR OUT_DIR   (BUILD_DIR: e.g. build/ci, with amcgen and reference_steps)
set -euo pipefail
build=$1; out=$2
design=$(dirname "$0")/../data/golden/design.json
vec=test/vectors/flight-adaptive-impedance.bin
count() {  # count FUNCTION_PATTERN COMMAND...: instructions inside FUNCTION (inclusive) / its calls
  local pat=$1; shift
  local f; f=$(mktemp)
  valgrind --tool=callgrind --callgrind-out-file="$f" --toggle-collect="$pat" "$@" >/dev/null 2>&1
  callgrind_annotate "$f" 2>/dev/null | awk '/PROGRAM TOTALS/ { gsub(",", "", $1); print $1; exit }'
  rm -f "$f"
}
printf '%-10s %14s %14s %10s %10s %12s\n' numeric 'instr/step' 'reference' ratio floor 'x floor'
ref_total=
for n in float32 fixed32 double; do
  pkg=$out/navio2-$n
  "$build/amcgen" generate "$design" --numeric $n --out "$out" >/dev/null
  "$build/amcgen" build "$pkg" --for host >/dev/null
  nsteps=$(python3 -c "
import struct, sys
b = open(sys.argv[1], 'rb').read(); i = b.index(b'AMCVEC1\0') + 8
ni, ns, nr = struct.unpack_from('<III', b, i); i += 12; k = 0
for _ in range(nr):
    c = b[i:i + 1]; i += 1
    if c == b'I': i += 8 * ni; k += 1
    elif c == b'S': i += 8 * ns
print(k)" "$pkg/$vec")
  [ -n "$ref_total" ] || ref_total=$(count 'amcgen::CompositeController::step*' "$build/tests/reference_steps" "$pkg" "$pkg/$vec")
  gen_total=$(count amc_step "$pkg/build/host/amc_equiv_runner" "$pkg/$vec" "$out/results.bin")
  floor=$(python3 -c "import json; print(json.load(open('$pkg/manifest.json'))['operations']['total'])")
  python3 -c "
g = $gen_total / $nsteps; r = $ref_total / $nsteps; f = $floor
print('%-10s %14.0f %14.0f %10.3f %10d %12.2f' % ('$n', g, r, g / r, f, g / f))"
done
