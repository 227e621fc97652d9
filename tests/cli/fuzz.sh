#!/usr/bin/env bash
# Short libFuzzer runs, compiled with clang and -fsanitize=fuzzer,address,undefined: over the generated
# step of the default design, float32 and fixed32 (tests/fuzz/step_fuzz.cc: no crash, no sanitizer report,
# commands finite and within their limits, mu_hat within M), and over the spec loader
# (tests/fuzz/spec_fuzz.cc: a spec whose numbers are finite and masses positive, or an InputError naming
# the file; seeded with design/specs/ and tests/data/bad_specs/). The long-run figures are in the README.
# The packages are those `amcgen all` generated in all.sh (the ctest fixture cli_all_packages, in OUT).
# AMCGEN_NUMERICS_LIB (set by ctest): the numerics library, built by the project's compiler, which holds
# Eigen's decompositions that the loader's sources, compiled here with clang, declare extern.
#   fuzz.sh AMCGEN SRC OUT [RUNS]      (RUNS: libFuzzer -runs, default 4000)
set -uo pipefail
src=$2; out=$3; runs=${4:-4000}
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
if ! command -v clang++ >/dev/null 2>&1; then echo "FAIL: clang++ not found (tools/debian-packages.txt: clang, libclang-rt-14-dev)"; exit 1; fi
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# The spec loader: its two sources instrumented (coverage and sanitizers) and compiled alongside the
# step's targets below; Eigen's decompositions (amcgen/numerics/eigen_instances.h) come from the library.
sanitize="-fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all"
loader_flags="-std=c++17 -O1 -g0 -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -I $src/design
  -isystem /usr/include/eigen3 -include $src/design/amcgen/numerics/eigen_instances.h"
for f in design/amcgen/model/spec.cc design/amcgen/model/yaml_read.cc tests/fuzz/spec_fuzz.cc; do
  clang++ $loader_flags -c "$src/$f" -o "$tmp/$(basename "$f" .cc).o" 2>"$tmp/$(basename "$f" .cc).log" &
done
loader_pids=$(jobs -p)

for n in float32 fixed32; do
  pkg=$out/navio2-$n
  check "$n: the package of cli.all is there" "[ -s $pkg/src/controller.cpp ] && [ -s $pkg/manifest.json ]"
  defs=$(python3 -c "
import json
m = json.load(open('$pkg/manifest.json'))['interface']; d = json.load(open('$pkg/design.json'))
tau = ','.join(repr(l['tau_max']) for l in d['arm']['links'])
flags = ','.join(str(i) for i, x in enumerate(m['inputs']) if x in ('adaptive', 'impedance', 'arm_earth', 'arm_ref_held'))
mu = [i for i, x in enumerate(m['states']) if x.startswith('mu_hat_')]
print('-DAMC_FUZZ_TAU_MAX=%s -DAMC_FUZZ_M=%r -DAMC_FUZZ_MU0=%d -DAMC_FUZZ_NMU=%d -DAMC_FUZZ_FLAGS=%s' % (tau, d['disturbance_bound']['M'], mu[0], len(mu), flags))")
  clang++ -std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -ffp-contract=off \
    $defs -I "$pkg/include" "$pkg/src/controller.cpp" "$src/tests/fuzz/step_fuzz.cc" -o "$tmp/fuzz_$n" 2>"$tmp/cc_$n.log"
  check "$n: the fuzz target compiles with clang (fuzzer, address, undefined)" "[ $? -eq 0 ] || { cat $tmp/cc_$n.log; false; }"
  mkdir -p "$tmp/corpus_$n"
  (cd "$tmp" && UBSAN_OPTIONS=halt_on_error=1 "./fuzz_$n" -runs="$runs" -seed=1 -max_len=2200 -len_control=0 "corpus_$n" >"$tmp/run_$n.log" 2>&1)
  check "$n: $runs runs without a crash, a sanitizer report or a limit broken" "[ $? -eq 0 ] || { tail -30 $tmp/run_$n.log; false; }"
  grep -E '^#[0-9]+.*(DONE|pulse)' "$tmp/run_$n.log" | tail -1
done

compiled=0
for p in $loader_pids; do wait "$p" || compiled=1; done
[ $compiled -eq 0 ] && clang++ $sanitize "$tmp/spec_fuzz.o" "$tmp/spec.o" "$tmp/yaml_read.o" "${AMCGEN_NUMERICS_LIB:?set by ctest}" \
  -lyaml-cpp -lfmt -lnlopt -lumfpack -o "$tmp/spec_fuzz" 2>"$tmp/spec_link.log"
check "spec loader: the fuzz target compiles with clang (fuzzer, address, undefined)" \
  "[ -x $tmp/spec_fuzz ] || { cat $tmp/spec.log $tmp/yaml_read.log $tmp/spec_fuzz.log $tmp/spec_link.log; false; }"
mkdir -p "$tmp/corpus_spec"
cp "$src"/design/specs/*.yaml "$src"/tests/data/bad_specs/*.yaml "$tmp/corpus_spec/"
seeds=$(ls "$tmp/corpus_spec" | wc -l)
(cd "$tmp" && UBSAN_OPTIONS=halt_on_error=1 ./spec_fuzz -runs="$runs" -seed=1 -max_len=16384 corpus_spec >"$tmp/run_spec.log" 2>&1)
check "spec loader: $runs runs from $seeds seeds without a crash, a sanitizer report or a broken promise" \
  "[ $? -eq 0 ] || { tail -30 $tmp/run_spec.log; false; }"
grep -E '^#[0-9]+.*(DONE|pulse)' "$tmp/run_spec.log" | tail -1
exit $fail
