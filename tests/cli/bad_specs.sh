#!/usr/bin/env bash
# Bad input refused well (issue 12 item 4): every spec of tests/data/bad_specs/ and a few made here
# (an empty, a binary and an oversized file) makes `amcgen design FILE --out DIR` and `amcgen generate
# FILE --out DIR` exit 2 with "amcgen: FILE:LINE: KEY: ..." on stderr, naming the key of the file's
# "# expect: KEY at line LINE" comment, and leave DIR unwritten. Then well-formed specs whose design
# fails a check exit 1, name the check on stdout and in design.md, and write the report (design.json,
# design.md and its plots) only; `generate` writes no code and leaves a package generated before alone.
#   bad_specs.sh AMCGEN SRC
set -uo pipefail
amcgen=$1; src=$2
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# refused FILE KEY LINE: for design and generate, exit 2, the message names FILE, LINE and KEY, nothing written.
refused() {
  local file=$1 key=$2 line=$3 rc cmd
  for cmd in design generate; do
    rm -rf "$tmp/x"
    $amcgen $cmd "$file" --out "$tmp/x" >"$tmp/out" 2>"$tmp/err"; rc=$?
    python3 - "$file" "$key" "$line" "$tmp/err" <<'EOF2'
import sys
file, key, line, err = sys.argv[1:]
text = open(err, errors='replace').read()
want = f'amcgen: {file}:{line}: {key}: '
sys.exit(0 if text.startswith(want) and text.count('\n') == 1 else 1)
EOF2
    local named=$?
    if [ $rc -eq 2 ] && [ $named -eq 0 ] && [ ! -e "$tmp/x" ] && [ ! -s "$tmp/out" ]; then
      echo "ok: $cmd $(basename "$file"): $(cat "$tmp/err")"
    else
      echo "FAIL: $cmd $(basename "$file"): exit $rc (want 2), want 'amcgen: $file:$line: $key: ...' alone on stderr" \
           "and nothing written; got: $(head -c 400 "$tmp/err")"
      fail=1
    fi
  done
}

n=0
for f in "$src"/tests/data/bad_specs/*.yaml; do
  expect=$(sed -n '1s/^# expect: \(.*\) at line \([0-9]*\)$/\1 \2/p' "$f")
  if [ -z "$expect" ]; then echo "FAIL: $f: first line is not '# expect: KEY at line LINE'"; fail=1; continue; fi
  refused "$f" ${expect% *} ${expect##* }
  n=$((n + 1))
done
check "the corpus holds at least 30 bad specs ($n)" "[ $n -ge 30 ]"

# Files that cannot be committed usefully: made here.
: >"$tmp/empty.yaml"
refused "$tmp/empty.yaml" "<document>" 0
head -c 64 /dev/urandom >"$tmp/binary.yaml"
printf '\0' >>"$tmp/binary.yaml"  # at least one byte YAML never allows, whatever the random ones are
# The line of the first bad byte depends on the random bytes: accept any, and require the reason.
rm -rf "$tmp/x"; $amcgen design "$tmp/binary.yaml" --out "$tmp/x" >/dev/null 2>"$tmp/err"; rc=$?
check "binary file: exit 2, 'not a text file', nothing written" \
  "[ $rc -eq 2 ] && grep -qE '^amcgen: $tmp/binary.yaml:[0-9]+: <document>: not a text file' $tmp/err && [ ! -e $tmp/x ]"
# 5 MB of comments: valid YAML, refused by its size alone (the 4 MiB limit), before it is read.
yes '# padding padding padding padding padding padding padding padding' | head -c 5000000 >"$tmp/big.yaml"
refused "$tmp/big.yaml" "<document>" 0
check "oversized file: the message states the limit" "grep -q 'over the 4 MiB limit' $tmp/err"

# Well-formed specs whose design fails a check: exit 1, the check named on stdout and in design.md,
# the report written and nothing else (the design writes no code).
spec=$src/design/specs/ducted_fan_am.yaml
report_only() {  # DIR: design.json, design.md, the plots (PNG, plots/) and nothing else
  ! ls -A "$1" | grep -qvE '^(design\.json|design\.md|plots|[a-z_]+\.png)$'
}
failing() {  # NAME CHECK SPEC_TEXT_FILE
  local name=$1 check_name=$2 file=$3 rc
  $amcgen design "$file" --out "$tmp/$name" >"$tmp/$name.out" 2>"$tmp/$name.err"; rc=$?
  check "$name: exit 1" "[ $rc -eq 1 ]"
  check "$name: '$check_name' fails on stdout" "grep -qF '[FAIL] $check_name' $tmp/$name.out"
  check "$name: design.md names the failing check" "grep -qF '| $check_name | all | **no** |' $tmp/$name/design.md"
  check "$name: design.json says fail" "python3 -c \"import json,sys; d=json.load(open('$tmp/$name/design.json')); sys.exit(0 if d['verdict']=='fail' and any(c['name']=='$check_name' and not c['holds'] for c in d['conditions']) else 1)\""
  check "$name: only the report is written" "report_only $tmp/$name"
}

# An imported K = 0 leaves A_bc = A_b, whose psi integrator (and the others) are not stable.
python3 "$src/tests/cli/zero_K_spec.py" "$spec" "$tmp/zero_K.yaml"
failing zero_K "inner loop stabilises A_b - B_b K" "$tmp/zero_K.yaml"
check "zero_K: the unstable eigenvalues are named" "grep -F '[FAIL] inner loop stabilises A_b - B_b K' $tmp/zero_K.out | grep -q 'eigenvalue(s) with Re >= 0: 0'"
check "zero_K: the steps that need a stable A_bc are reported as not run" \
  "grep -q 'Lyapunov equation (21), conditions (23), bounds (29)-(35) (all): not run: A_bc is not Hurwitz' $tmp/zero_K.out"
check "zero_K: no solver message reaches the user" "! grep -q 'singular equation' $tmp/zero_K.out $tmp/zero_K.err"

# A filter with C(0) = 1/2 on channel rol and a pole at s = +2 on channel pit: (23a) fails on both.
# (s - 2)(s^2 + 10 s + 100) = s^3 + 8 s^2 + 80 s - 200, so -200 / that has C(0) = 1 and the pole at +2.
python3 - "$spec" "$tmp/bad_filter.yaml" <<'EOF'
import sys
text = open(sys.argv[1]).read()
start = text.index('  filter:'); end = text.index('\n', text.index('den', start))
chan = ['{num: [1000], den: [1, 24, 240, 1000]}'] * 4
chan[1] = '{num: [500], den: [1, 24, 240, 1000]}'
chan[2] = '{num: [-200], den: [1, 8, 80, -200]}'
open(sys.argv[2], 'w').write(text[:start] + '  filter: {channels: [' + ', '.join(chan) + ']}' + text[end:])
EOF
$amcgen design "$tmp/bad_filter.yaml" --out "$tmp/bad_filter" >"$tmp/bad_filter.out" 2>"$tmp/bad_filter.err"; rc=$?
check "bad_filter: exit 1" "[ $rc -eq 1 ]"
check "bad_filter: C(0) = 1/2 fails (23a) on rol, with the DC gain" "grep -qF '[FAIL] (23a) C(0) = I (rol): c_2(0) = 0.5' $tmp/bad_filter.out"
check "bad_filter: the pole at +2 fails (23a) on pit" "grep -qF '[FAIL] (23a) C(s) stable (pit)' $tmp/bad_filter.out"
check "bad_filter: design.md lists both" \
  "grep -qF '| (23a) C(0) = I | rol | **no** |' $tmp/bad_filter/design.md && grep -qF '| (23a) C(s) stable | pit | **no** |' $tmp/bad_filter/design.md"
check "bad_filter: only the report is written" "report_only $tmp/bad_filter"

# adaptive.gamma: 1e300, far beyond what the sampled law tolerates: the check names the largest stable
# Gamma, and no numerical internals (a transfer function evaluated at its pole) reach the user.
sed 's/^  gamma: 1000 .*/  gamma: 1e300/' "$spec" >"$tmp/huge_gamma.yaml"
check "huge_gamma: the spec says gamma: 1e300" "grep -q '^  gamma: 1e300$' $tmp/huge_gamma.yaml"
failing huge_gamma "discrete adaptation stable" "$tmp/huge_gamma.yaml"
check "huge_gamma: the check says how large adaptive.gamma may be" \
  "grep -F '[FAIL] discrete adaptation stable' $tmp/huge_gamma.out | grep -q 'adaptive.gamma must be below [0-9]'"
check "huge_gamma: no solver message reaches the user" "! grep -q 'is a pole' $tmp/huge_gamma.out $tmp/huge_gamma.err"

# adaptive.predictor_gain: 0, the paper's predictor: its estimation mode (13.1 Hz) grows in contact, and the
# gate "coupled loop stable in contact (rho < 1)" fails with the growing mode's frequency, growth and shape.
sed 's/^  predictor_gain: [0-9.]* /  predictor_gain: 0 /' "$spec" >"$tmp/paper_predictor.yaml"
check "paper_predictor: the spec says predictor_gain: 0" "grep -q '^  predictor_gain: 0 ' $tmp/paper_predictor.yaml"
gate="coupled loop stable in contact (rho < 1)"
$amcgen design "$tmp/paper_predictor.yaml" --out "$tmp/paper_predictor" >"$tmp/paper_predictor.out" 2>&1; rc=$?
check "paper_predictor: exit 1" "[ $rc -eq 1 ]"
check "paper_predictor: the gate fails on stdout with rho, the growing mode's s, frequency and shape" \
  "grep -F '[FAIL] $gate' $tmp/paper_predictor.out | grep -qE 'rho = 1\.[0-9]+ >= 1; growing mode: .*s = \+[0-9.]+ \+- [0-9.]+i 1/s \([0-9.]+ Hz\); moves '"
check "paper_predictor: design.md and design.json name it" \
  "grep -qF -- '- [FAIL] $gate' $tmp/paper_predictor/design.md && python3 -c \"import json,sys; d=json.load(open('$tmp/paper_predictor/design.json')); sys.exit(0 if d['verdict']=='fail' and [c['name'] for c in d['conditions'] if not c['holds']]==['$gate'] else 1)\""
check "paper_predictor: only the report is written" "report_only $tmp/paper_predictor"

# amcgen generate from a spec whose design fails: exit 1, the report only, a package generated before untouched.
mkdir -p "$tmp/gen/navio2-fixed32" && echo previous >"$tmp/gen/navio2-fixed32/marker.h"
$amcgen generate "$tmp/zero_K.yaml" --out "$tmp/gen" >"$tmp/gen.out" 2>"$tmp/gen.err"; rc=$?
check "generate zero_K: exit 1, no code generated" "[ $rc -eq 1 ] && grep -q 'no code generated' $tmp/gen.err"
check "generate zero_K: the failing check is named" "grep -qF '[FAIL] inner loop stabilises A_b - B_b K' $tmp/gen.out"
check "generate zero_K: the report and nothing else beside the earlier package" \
  "! ls -A $tmp/gen | grep -qvE '^(design\.json|design\.md|plots|[a-z_]+\.png|navio2-fixed32)$' && [ -s $tmp/gen/design.md ]"
check "generate zero_K: the earlier package is untouched" \
  "[ \"\$(ls -A $tmp/gen/navio2-fixed32)\" = marker.h ] && [ \"\$(cat $tmp/gen/navio2-fixed32/marker.h)\" = previous ]"
exit $fail
