#!/usr/bin/env bash
# Contracts of `amcgen build` and `amcgen equiv` on the default design, for float32 (the Navio2 default)
# and fixed32: the flight-code rules of the compiled step (warnings as errors on the host and armhf, no
# heap, exception or libm referenced), size and stack in the manifest, and back-to-back equivalence on
# the host and on armhf under qemu-arm (bit-identical to the model and to each other, within the
# tolerances, and the closed loop within 1 %), written to PKG/equivalence.json. The packages are those
# `amcgen all` generated, built and checked in all.sh (the ctest fixture cli_all_packages, in OUT);
# what changes a package works on a copy.
#   equiv.sh AMCGEN SRC OUT
set -uo pipefail
amcgen=$1; src=$2; out=$3
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
design=$out/design.json

for n in float32 fixed32; do
  pkg=$out/navio2-$n
  check "$n: built for the host and armhf (-Wall -Wextra -Wpedantic -Wconversion -Wdouble-promotion -Wshadow -Werror)" \
    "[ -s $pkg/build/host/CMakeFiles/amc_controller.dir/src/controller.cpp.o ] && [ -s $pkg/build/target/CMakeFiles/amc_controller.dir/src/controller.cpp.o ]"
  for t in host target; do
    obj=$pkg/build/$t/CMakeFiles/amc_controller.dir/src/controller.cpp.o
    check "$n ($t): the step references no allocation, no exception and no libm beyond the correctly rounded sqrt and fmod" \
      "[ -s $obj ] && ! nm -u $obj | grep -E 'malloc|calloc|realloc|_Znw|_Zna|__cxa_throw|__cxa_allocate_exception|\b(sin|cos|tan|exp|log|pow)f?\b'"
  done
  check "$n: code size and stack use recorded in the manifest" "python3 -c \"
import json, sys; m = json.load(open('$pkg/manifest.json'))['measured']
sys.exit(0 if m['arm-linux-gnueabihf']['text'] > 0 and m['arm-linux-gnueabihf']['stack']['amc_step']['kind'] == 'static' and m['host']['stack']['amc_step']['bytes'] > 0 else 1)\""

  # cppcheck on the package's hand-shaped code (the runner with the interface header). Not on
  # src/controller.cpp: its step is one straight-line function of ~1150 single-assignment temporaries,
  # on which cppcheck 2.10's value-flow analysis runs for over 15 minutes; that code is checked instead
  # by construction (check_program: every operand written before it is read, each signal written once),
  # by the warnings above on two compilers, and bit for bit against its model below.
  if command -v cppcheck >/dev/null 2>&1; then
    cppcheck --quiet --error-exitcode=1 --enable=warning,performance,portability --std=c++17 \
      -I "$pkg/include" "$pkg/test/equiv_runner.cpp" >"$tmp/cppcheck.out" 2>&1
    check "$n: cppcheck finds nothing in the runner and the interface header" "[ $? -eq 0 ] || { cat $tmp/cppcheck.out; false; }"
  fi
  check "$n: equivalence.json: both builds pass, bit-identical to the model and to each other, every output within its tolerance" "python3 -c \"
import json, sys
j = json.load(open('$pkg/equivalence.json'))
b = {x['build']: x for x in j['builds']}
ok = set(b) == {'host', 'armhf-qemu'} and j['host_target_identical'] and j['pass']
for x in b.values():
    ok = ok and x['pass'] and x['bit_identical_to_model'] and x['steps'] > 10000
    ok = ok and all(s['max_abs_error'] <= s['tolerance'] for s in x['signals']) and len(x['signals']) == 7
sys.exit(0 if ok else 1)\""
  # Normwise per unit: every figure within 1 % of the largest reference figure of its group (positions,
  # attitudes, forces, the impact count; closed_loop.h).
  check "$n: the closed loop (flight, contact) within 1 % of the reference, no divergence" "python3 -c \"
import json, sys
c = json.load(open('$pkg/equivalence.json'))['closed_loop']
ok = [x['scenario'] for x in c] == ['flight', 'contact'] and all(x['pass'] and not x['package_diverged'] for x in c)
groups = [['rmse_x_b', 'rmse_y_b', 'rmse_z_b'], ['rmse_phi', 'rmse_theta', 'rmse_psi'], ['first_impact_N', 'max_force_N'], ['impacts']]
for x in c:
    f = {g['name']: g for g in x['figures']}
    for grp in groups:
        if grp[0] not in f:
            continue
        scale = max(abs(f[k]['reference']) for k in grp)
        ok = ok and all(abs(f[k]['package'] - f[k]['reference']) <= max(0.01 * scale, 1e-6) for k in grp)
ok = ok and any(f['name'] == 'first_impact_N' and f['reference'] > 0 for f in c[1]['figures'])
sys.exit(0 if ok else 1)\""
done

# `--for target` alone (on a copy: equiv writes equivalence.json): the armhf build only.
cp -r "$out/navio2-fixed32" "$tmp/fixed32"
$amcgen equiv "$tmp/fixed32" --for target >"$tmp/et.out" 2>&1; rc=$?
check "fixed32: equiv --for target exits 0 and checks armhf alone" "[ $rc -eq 0 ] && python3 -c \"
import json, sys; j = json.load(open('$tmp/fixed32/equivalence.json'))
sys.exit(0 if [b['build'] for b in j['builds']] == ['armhf-qemu'] and j['pass'] else 1)\" || { cat $tmp/et.out; false; }"

# amcgen simulate --controller: the float32 host build flies the contact scenario in place of the
# reference, figures within 1 % of the reference's own flight.
pkg=$out/navio2-float32
spec=$tmp/spec.yaml
python3 -c "import json; open('$spec', 'w').write(json.load(open('$design'))['spec']['text'])"
$amcgen simulate "$spec" --scenario contact --vehicle adaptive --arm impedance --json --out "$tmp/ref" >"$tmp/ref.json" 2>"$tmp/ref.err"
$amcgen simulate "$spec" --scenario contact --vehicle adaptive --arm impedance --json --out "$tmp/gen" \
  --controller "$pkg" >"$tmp/gen.json" 2>"$tmp/gen.err"; rc=$?
check "simulate --controller PKG: the package flies contact (exit 0)" "[ $rc -eq 0 ] || { cat $tmp/gen.err; false; }"
check "simulate --controller PKG: RMSE and contact forces within 1 % of the reference controller's" "python3 -c \"
import json, sys
a = json.load(open('$tmp/ref.json')); b = json.load(open('$tmp/gen.json'))
pairs = [(a['rmse'][k], b['rmse'][k]) for k in a['rmse']] + [(a['contact']['first_impact_N'], b['contact']['first_impact_N']), (a['contact']['max_force_N'], b['contact']['max_force_N'])]
sys.exit(0 if a['contact']['first_impact_N'] > 0 and all(abs(y - x) <= max(0.01 * abs(x), 1e-6) for x, y in pairs) else 1)\""
$amcgen simulate "$src/design/specs/paper_as_published.yaml" --scenario contact --vehicle adaptive --arm impedance \
  --controller "$pkg" --out "$tmp/other" >"$tmp/other.out" 2>&1; rc=$?
check "simulate --controller with a package of another spec: exit 2, nothing written" "[ $rc -eq 2 ] && grep -q 'another spec' $tmp/other.out && [ ! -e $tmp/other ]"

# The tolerances are the manifest's, never the errors': tightened below the errors, equiv fails (exit 1).
cp -r "$out/navio2-float32" "$tmp/float32"
pkg=$tmp/float32
python3 -c "
import json; p = '$pkg/manifest.json'; m = json.load(open(p))
m['tolerances']['outputs'] = {k: 1e-12 for k in m['tolerances']['outputs']}
open(p, 'w').write(json.dumps(m, indent=2) + '\n')"
$amcgen equiv "$pkg" --for host >"$tmp/tight.out" 2>&1; rc=$?
check "tolerances below the errors: equiv exits 1 naming the output" "[ $rc -eq 1 ] && grep -q 'beyond the tolerance' $tmp/tight.out"
# A package edited by hand is not the one its design gives: refused.
echo "// edited" >>"$pkg/src/controller.cpp"
$amcgen equiv "$pkg" --for host >"$tmp/edit.out" 2>&1; rc=$?
check "an edited controller.cpp: equiv refuses it (exit 1), naming the file" "[ $rc -ne 0 ] && grep -q 'controller.cpp differs' $tmp/edit.out"

# A package moved after its build (amcgen all builds in its staging folder, then moves it into place; a
# user copies it): its build trees record where they were configured, and `amcgen build` configures
# them afresh where the package now is instead of failing on CMake's "different directory".
cp -r "$out/navio2-float32" "$tmp/moved"
$amcgen build "$tmp/moved" --for host >"$tmp/moved.out" 2>&1; rc=$?
check "a moved package: amcgen build exits 0 and its host tree is now configured where it is" \
  "[ $rc -eq 0 ] && grep -qx 'CMAKE_CACHEFILE_DIR:INTERNAL=$tmp/moved/build/host' $tmp/moved/build/host/CMakeCache.txt || { cat $tmp/moved.out; false; }"
exit $fail
