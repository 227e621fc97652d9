#!/usr/bin/env bash
# Contracts of `amcgen all` (issue 12 item 1): the whole chain (design, verification, generation, the
# builds for the host and armhf, equivalence on both) in one command, with progress on stderr, `--json`,
# DIR/report.md and DIR/report.json; exit 0 pass, 1 a check failed (the report, no code), 2 invalid
# input (nothing written). The packages it leaves in OUT (the default numeric types, float32 and fixed32,
# built for the host and armhf, with their equivalence.json) are the fixture of equiv.sh.
#   all.sh AMCGEN SRC OUT
set -uo pipefail
amcgen=$1; src=$2; out=$3
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
spec=$src/design/specs/ducted_fan_am.yaml

rm -rf "$out"
$amcgen all "$spec" --out "$out" --json >"$tmp/a.json" 2>"$tmp/a.err"; rc=$?
check "the default spec, the default numeric types: exit 0" "[ $rc -eq 0 ] || { cat $tmp/a.err; false; }"
check "progress on stderr: every step announced, then its time" \
  "grep -qx 'amcgen all: design and verification \.\.\.' $tmp/a.err && grep -qE '^amcgen all: design and verification done in [0-9]+\.[0-9] s$' $tmp/a.err &&
   grep -qE '^amcgen all: build float32 for target done in [0-9.]+ s$' $tmp/a.err &&
   grep -qE '^amcgen all: equivalence float32 \(host, armhf under qemu-arm\) done in [0-9.]+ s$' $tmp/a.err"
check "--json prints report.json itself" "cmp -s $tmp/a.json $out/report.json"
check "report.json: the design passes, the package is equivalent on the host and on armhf, every step timed" "python3 -c \"
import json, sys
r = json.load(open('$out/report.json'))
p = r['packages']
ok = r['pass'] and r['design']['pass'] and all(c['holds'] for c in r['design']['checks'])
ok = ok and [x['numeric'] for x in p] == ['float32', 'fixed32']
for x in p:
    e = x['equivalence']
    ok = ok and x['pass'] and e['pass'] and e['host_target_identical'] and x['package'] == '$out/navio2-' + x['numeric']
    ok = ok and sorted(b['build'] for b in e['builds']) == ['armhf-qemu', 'host'] and all(b['bit_identical_to_model'] for b in e['builds'])
    ok = ok and x['build']['target']['text'] > 0 and x['operations_per_step'] > 1000
steps = [s['step'] for s in r['steps']]
want = ['design and verification']
for n in ('float32', 'fixed32'):
    want += ['generate ' + n, 'build ' + n + ' for host', 'build ' + n + ' for target', 'equivalence ' + n + ' (host, armhf under qemu-arm)']
ok = ok and steps == want
# The packages, and each one's host and armhf builds, are made concurrently: the wall time is at most the
# steps' sum, at least the design's plus the longest package chain (generate, the longer build, equivalence).
S = {s['step']: s['seconds'] for s in r['steps']}
chain = lambda n: S['generate ' + n] + max(S['build ' + n + ' for host'], S['build ' + n + ' for target']) + \
    S['equivalence ' + n + ' (host, armhf under qemu-arm)']
longest = max(chain(n) for n in ('float32', 'fixed32'))
ok = ok and abs(sum(S.values()) - r['step_seconds_sum']) < 1e-9
ok = ok and S['design and verification'] + longest - 1e-6 <= r['total_seconds'] <= r['step_seconds_sum'] + 1.0
sys.exit(0 if ok else 1)\""
check "report.md: the verdict, the package's figures and the design's plots beside it" \
  "grep -qF 'Verdict: **pass**' $out/report.md && grep -qF '| host | ' $out/report.md && grep -qF '![disk_margin](disk_margin.png)' $out/report.md && [ -s $out/disk_margin.png ]"
check "the package, built and checked, beside the design" "[ -s $out/navio2-float32/equivalence.json ] && [ -s $out/design.json ]"

# Atomic output (issue 12 item 3). An interrupted run leaves the previous output as it was, and the
# staging folder it leaves beside it is removed by the next run.
sums() { (cd "$1" && find . -type f -exec sha256sum {} + | sort); }
sums "$out" >"$tmp/out.sums"
stage_of() { echo "$(dirname "$out")/.$(basename "$out").staging-$1"; }
$amcgen all "$spec" --out "$out" >/dev/null 2>&1 &
pid=$!
for _ in $(seq 200); do [ -d "$(stage_of $pid)" ] && break; sleep 0.05; done
kill -9 $pid; wait $pid 2>/dev/null
check "an interrupted run: its staging folder beside the output, the output untouched" \
  "[ -d $(stage_of $pid) ] && diff $tmp/out.sums <(sums $out) >/dev/null"
# A failing run over a passing one: exit 1, the previous output byte for byte, this run's report in failed/.
python3 "$src/tests/cli/zero_K_spec.py" "$spec" "$tmp/zero_K.yaml"
$amcgen all "$tmp/zero_K.yaml" --out "$out" >"$tmp/f.out" 2>"$tmp/f.err"; rc=$?
check "a failing run over a passing one: exit 1, the previous output untouched, its own in failed/" \
  "[ $rc -eq 1 ] && diff $tmp/out.sums <(sums $out | grep -v ' ./failed/') >/dev/null && grep -qF '$out/failed/report.md: fail' $tmp/f.out &&
   python3 -c \"import json, sys; r = json.load(open('$out/failed/report.json')); sys.exit(0 if not r['pass'] and r['output'] == '$out/failed' else 1)\""
check "the next run removed the interrupted run's staging folder, and its own" \
  "[ ! -e $(stage_of $pid) ] && ! ls -A $(dirname $out) | grep -q '^\.$(basename $out)\.staging-'"
rm -rf "$out/failed"
mkdir -p "$tmp/foreign" && echo keep >"$tmp/foreign/notes.txt"
$amcgen all "$spec" --out "$tmp/foreign" >"$tmp/g.out" 2>"$tmp/g.err"; rc=$?
check "a folder that is not an output of amcgen all: exit 2 naming --out, left alone" \
  "[ $rc -eq 2 ] && grep -q '^amcgen: $tmp/foreign:0: --out: exists and is not an output of .amcgen all.' $tmp/g.err && [ \"\$(ls -A $tmp/foreign)\" = notes.txt ]"

# Invalid input: exit 2 naming file, line and key; nothing written.
bad=$src/tests/data/bad_specs/nan_entry.yaml
$amcgen all "$bad" --out "$tmp/b" >"$tmp/b.out" 2>"$tmp/b.err"; rc=$?
check "a spec with a NaN: exit 2, file:line: key on stderr, nothing written" \
  "[ $rc -eq 2 ] && grep -q '^amcgen: $bad:[0-9]*: hover_model.A' $tmp/b.err && [ ! -e $tmp/b ] && ! ls -A $tmp | grep -q staging"
$amcgen all "$spec" --numeric float64 --out "$tmp/c" >"$tmp/c.out" 2>&1; rc=$?
check "an unknown numeric type: exit 2, nothing written" "[ $rc -eq 2 ] && [ ! -e $tmp/c ]"

# A well-formed spec whose design fails (an imported K = 0), with nothing before it: exit 1, the report
# and no code, in DIR itself.
$amcgen all "$tmp/zero_K.yaml" --out "$tmp/z" >"$tmp/z.out" 2>"$tmp/z.err"; rc=$?
check "a failing design: exit 1, the failing check named" "[ $rc -eq 1 ] && grep -qF '[FAIL] inner loop stabilises A_b - B_b K' $tmp/z.out"
check "a failing design: report.json says fail, no package generated" "python3 -c \"
import json, sys; r = json.load(open('$tmp/z/report.json'))
sys.exit(0 if not r['pass'] and not r['design']['pass'] and r['packages'] == [] else 1)\" && ! ls $tmp/z | grep -q navio2"
check "a failing design: report.md lists the failing check" "grep -qF 'FAIL inner loop stabilises A_b - B_b K' $tmp/z/report.md"
exit $fail
