#!/usr/bin/env bash
# Contracts of `amcgen regenerate NEW_SPEC --previous DIR/navio2-<numeric>` (issue 12 item 2): after a
# re-identification the package is regenerated from the new design, with a change report
# (DIR/regenerate.md, regenerate.json); a new design that fails keeps the previous package byte for byte
# and flags the conditions that newly fail; invalid input writes nothing. The previous package is a copy
# of the float32 package `amcgen all` made in all.sh (the ctest fixture cli_all_packages, in OUT).
#   regenerate.sh AMCGEN SRC OUT
set -uo pipefail
amcgen=$1; src=$2; out=$3
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
spec=$src/design/specs/ducted_fan_am.yaml
prev=$tmp/prev
mkdir -p "$prev" && cp -r "$out/navio2-float32" "$prev/"
sums() { (cd "$1" && find . -type f -exec sha256sum {} + | sort); }

# Re-identified: the altitude and roll authority of B_b changed (-20.9312 -> -22, 8.3494 -> 7.9).
sed 's/^    - \[-20\.9312,/    - [-22.0000,/; s/^    - \[  0,        8\.3494,/    - [  0,        7.9000,/' "$spec" >"$tmp/reid.yaml"
check "the re-identified spec changes two entries of B_b" "[ \$(diff $spec $tmp/reid.yaml | grep -c '^>') -eq 2 ]"
sums "$prev/navio2-float32" >"$tmp/before.sums"
$amcgen regenerate "$tmp/reid.yaml" --previous "$prev/navio2-float32" --json >"$tmp/r.json" 2>"$tmp/r.err"; rc=$?
check "re-identified: exit 0" "[ $rc -eq 0 ] || { cat $tmp/r.err; false; }"
check "--json prints regenerate.json" "cmp -s $tmp/r.json $prev/regenerate.json"
check "regenerate.json: B_b changed in 2 entries, A_b in none, K and the sources changed, nothing newly fails" "python3 -c \"
import json, sys
r = json.load(open('$prev/regenerate.json')); m = r['matrices']
ok = r['pass'] and m['B_b']['entries_changed'] == 2 and m['A_b']['entries_changed'] == 0 and m['K']['entries_changed'] > 0
ok = ok and abs(m['B_b']['max_abs_change'] - 1.0688) < 1e-9 and not any(c['newly_fails'] for c in r['conditions'])
src = {f['file']: f for f in r['sources']}
ok = ok and src['src/controller.cpp']['status'] == 'changed' and src['src/controller.cpp']['lines_added'] > 0
ok = ok and r['figures']['operations per step']['before'] > 1000 and r['figures']['operations per step']['after'] > 1000
sys.exit(0 if ok else 1)\""
check "the package is the new design's: its manifest names the new design's hash, its build trees are kept" \
  "python3 -c \"
import json, sys; a = json.load(open('$out/navio2-float32/manifest.json')); b = json.load(open('$prev/navio2-float32/manifest.json'))
sys.exit(0 if a['design_sha256'] != b['design_sha256'] else 1)\" && [ -d $prev/navio2-float32/build/host ]"
check "regenerate.md: the matrices, the figures and the changed sources" \
  "grep -qF '| B_b | 1.069e+00 |' $prev/regenerate.md && grep -qF '| src/controller.cpp | changed |' $prev/regenerate.md && grep -qF 'No condition fails that held before.' $prev/regenerate.md"

# A new design that fails (an imported K = 0): exit 1, the newly failing check flagged, the package untouched.
python3 "$src/tests/cli/zero_K_spec.py" "$spec" "$tmp/zero_K.yaml"
sums "$prev/navio2-float32" >"$tmp/ok.sums"
$amcgen regenerate "$tmp/zero_K.yaml" --previous "$prev/navio2-float32" >"$tmp/z.out" 2>"$tmp/z.err"; rc=$?
check "failing design: exit 1" "[ $rc -eq 1 ]"
check "failing design: the newly failing check is flagged on stdout and in regenerate.md" \
  "grep -qF 'NEWLY FAILS: inner loop stabilises A_b - B_b K' $tmp/z.out && grep -qF '**NEWLY FAILS** inner loop stabilises A_b - B_b K' $prev/regenerate.md"
check "failing design: the previous package stays byte for byte (build trees included)" "diff $tmp/ok.sums <(sums $prev/navio2-float32)"
check "failing design: its own report beside, saying why" "grep -qF '| inner loop stabilises A_b - B_b K | all | **no** |' $prev/regenerate/design.md"
check "failing design: regenerate.json says fail and keeps the old package" "python3 -c \"
import json, sys; r = json.load(open('$prev/regenerate.json'))
sys.exit(0 if not r['pass'] and 'kept' in r['outcome'] and 'sources' not in r else 1)\""

# Invalid input: exit 2, nothing written.
$amcgen regenerate "$spec" --previous "$tmp/nowhere/navio2-float32" >"$tmp/n.out" 2>"$tmp/n.err"; rc=$?
check "no previous package: exit 2 naming its manifest, nothing written" \
  "[ $rc -eq 2 ] && grep -q 'nowhere/navio2-float32/manifest.json:0: <document>: missing' $tmp/n.err && [ ! -e $tmp/nowhere ]"
$amcgen regenerate "$src/tests/data/bad_specs/nan_entry.yaml" --previous "$prev/navio2-float32" >"$tmp/b.out" 2>"$tmp/b.err"; rc=$?
check "a bad new spec: exit 2, the package untouched" "[ $rc -eq 2 ] && diff $tmp/ok.sums <(sums $prev/navio2-float32) >/dev/null"
mkdir -p "$tmp/renamed" && cp -r "$out/navio2-float32" "$tmp/renamed/my-package"
$amcgen regenerate "$tmp/reid.yaml" --previous "$tmp/renamed/my-package/" >"$tmp/m.out" 2>"$tmp/m.err"; rc=$?
check "a package folder not named <target>-<numeric>: exit 2, nothing written beside it" \
  "[ $rc -eq 2 ] && grep -q 'must be named navio2-float32' $tmp/m.err && [ \"\$(ls $tmp/renamed)\" = my-package ]"
exit $fail
