#!/usr/bin/env bash
# Contracts of `amcgen identify SPEC --log FILE... --out DIR` (issue 15): re-identification of the hover
# model of eq. (5) from closed-loop frequency sweeps, and identify -> regenerate.
#   1. The identified plant of eq. (4) (--plant identified), whose truth is the spec's A_b, B_b (the
#      arm's mu_m it applies is logged and enters as a measured disturbance), swept by the default sweep
#      design/scenarios/sweep.yaml (0.1-15 rad/s, 990 s at the spec's 400 Hz) with sensor noise;
#      identified from a start 30 % away from the truth: every entry of B_b above 1 within 5 %, every
#      non-kinematic entry of A_b above 0.05 within 10 % (issue 15's tolerances, none left out).
#   2. The nonlinear coupled plant with the spec's arm, swept by the default sweep, its logs without the
#      simulator's mu_m (as a flight log has none), checked on sweep_check.yaml (a log it was not
#      fitted on): the spec's model within the same tolerances, since the coupled plant with eq. (5)
#      read as the whole vehicle's linearises back to it; its model, through `amcgen regenerate
#      --hover-model`, passes every check of the design and replaces the package; the differences
#      from the spec's model are in identify.json and regenerate.json. A spec that names the identified
#      file (hover_model: DIR/hover_model.yaml) designs with it, and design.json records it in place.
#      The previous package is a copy (less its build trees) of the float32 package `amcgen all` made
#      in all.sh (the ctest fixture cli_all_packages, in OUT).
#   3. A bad-log corpus made from the held-out log: exit 2 naming the file and the reason.
# Every sweep flies the spec's 400 Hz (at 100 Hz the sensor noise has four times the density in the band,
# and A(w,r) is no longer coherent).
#   identify.sh AMCGEN SRC OUT
set -uo pipefail
amcgen=$1; src=$2; out=$3
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
spec=$src/design/specs/ducted_fan_am.yaml
data=$src/tests/data/ident
mk() { python3 "$src/tests/cli/ident_specs.py" "$@"; }
mk perturb "$spec" "$tmp/start.yaml"
mk matrices "$spec" "$tmp/truth.json"

# 1. The identified plant: the truth is the spec's model.
$amcgen simulate "$spec" --scenario "$src/design/scenarios/sweep.yaml" --plant identified --out "$tmp/logs" >/dev/null
lin=$tmp/logs/sweep_basic_pid.csv
$amcgen identify "$tmp/start.yaml" --log "$lin" --out "$tmp/lin" >"$tmp/lin.out" 2>"$tmp/lin.err"; rc=$?
rm -f "$lin"  # 209 MB
check "identified plant: exit 0, hover_model.yaml, identify.json, identify.md" \
  "[ $rc -eq 0 ] && [ -s $tmp/lin/hover_model.yaml ] && [ -s $tmp/lin/identify.json ] && [ -s $tmp/lin/identify.md ] || { cat $tmp/lin.err; false; }"
check "identify.md has the Bode plots of the four inputs (PNG files beside it) and the tables" \
  "for i in alt rol pit yaw; do [ -s $tmp/lin/bode_\$i.png ] && grep -qF \"![bode_\$i](bode_\$i.png)\" $tmp/lin/identify.md || exit 1; done;
   grep -qF '## Channels' $tmp/lin/identify.md && grep -qF '## Parameters' $tmp/lin/identify.md && grep -qF '## Time-domain check' $tmp/lin/identify.md"
# The truth, eq. (5): the spec's A_b, B_b, against the identified ones, and none flagged insensitive.
check "identified plant: B_b entries above 1 within 5 %, A_b's non-kinematic entries above 0.05 within 10 %" \
  "python3 $src/tests/cli/ident_tolerances.py $tmp/truth.json $tmp/lin/identify.json"
check "identified plant: the kinematic rows stay phi' = p, theta' = q, psi' = r" "python3 -c \"
import json, sys; A = json.load(open('$tmp/lin/identify.json'))['A']
sys.exit(0 if [A[6][3], A[7][4], A[8][5]] == [1, 1, 1] and sum(map(abs, A[6] + A[7] + A[8])) == 3 else 1)\""
check "identify.json: per channel cost, mean coherence and range; bounds; a validation on the fitted log, said so" "python3 -c \"
import json, sys; j = json.load(open('$tmp/lin/identify.json'))
c = j['channels']; p = j['parameters']; v = j['validation']
ok = len(c) >= 8 and all(0.6 <= x['mean_coherence'] <= 1 and x['omega_range_rad_s'][0] < x['omega_range_rad_s'][1] for x in c)
ok = ok and len(p) == 26 and all(x['cr_bound'] >= 0 for x in p) and v['independent'] is False and j['cost']['average'] < j['cost']['average_start']
sys.exit(0 if ok else 1)\""

# 2. The nonlinear coupled plant, the default sweep, its logs without the simulator's mu_m columns (as a
# flight log has none), checked on a log the fit has not seen, then regenerate.
nomu() { cut -d, -f"$(head -1 "$1" | tr ',' '\n' | grep -vn '^mu[0-9]$' | cut -d: -f1 | paste -sd,)" "$1" >"$2"; }
$amcgen simulate "$spec" --scenario "$src/design/scenarios/sweep.yaml" --out "$tmp/logs" >/dev/null
$amcgen simulate "$spec" --scenario "$data/sweep_check.yaml" --out "$tmp/logs" >/dev/null
nomu "$tmp/logs/sweep_basic_pid.csv" "$tmp/nl_sweep.csv" && rm -f "$tmp/logs/sweep_basic_pid.csv"
nomu "$tmp/logs/sweep_check_basic_pid.csv" "$tmp/nl_check.csv"
$amcgen identify "$spec" --log "$tmp/nl_sweep.csv" --log "$tmp/nl_check.csv" --out "$tmp/nl" --json \
  >"$tmp/nl.json" 2>"$tmp/nl.err"; rc=$?
rm -f "$tmp/nl_sweep.csv"
check "nonlinear plant: exit 0, --json prints identify.json, fitted without a measured mu_m" \
  "[ $rc -eq 0 ] && cmp -s $tmp/nl.json $tmp/nl/identify.json && grep -q '\"disturbance_mu_m\": false' $tmp/nl.json || { cat $tmp/nl.err; false; }"
# The coupled plant with eq. (5) read as the whole vehicle's (the default) linearises back to the spec's
# A_b, B_b: flown and identified from its sensors and commands alone, it must give them back.
check "nonlinear plant: the spec's model within the same tolerances (the simulator embodies the vehicle reading)" \
  "python3 $src/tests/cli/ident_tolerances.py $tmp/truth.json $tmp/nl/identify.json"
check "nonlinear plant: the time-domain check on the held-out log, Theil's coefficient within Tischler's 0.25" "python3 -c \"
import json, sys; v = json.load(open('$tmp/nl/identify.json'))['validation']
print('  theil mean', round(v['theil_mean'], 4), 'on', v['log'])
sys.exit(0 if v['independent'] and v['log'].endswith('nl_check.csv') and v['theil_mean'] < 0.25 else 1)\""
mk matrices "$tmp/nl/hover_model.yaml" "$tmp/nl_section.json"
check "hover_model.yaml: the spec's section with the identified A, B (to the 9 digits written)" "python3 -c \"
import json, sys; h = json.load(open('$tmp/nl_section.json')); j = json.load(open('$tmp/nl/identify.json')); s = json.load(open('$tmp/truth.json'))
close = lambda P, Q: all(abs(p - q) <= 5e-9 * abs(q) for a, b in zip(P, Q) for p, q in zip(a, b))
ok = close(h['A'], j['A']) and close(h['B'], j['B']) and all(h[k] == s[k] for k in ('states', 'inputs', 'outputs'))
sys.exit(0 if ok else 1)\""
mkdir -p "$tmp/prev/navio2-float32"
for f in "$out/navio2-float32"/*; do [ "${f##*/}" = build ] || cp -r "$f" "$tmp/prev/navio2-float32/"; done
$amcgen regenerate "$spec" --hover-model "$tmp/nl/hover_model.yaml" --previous "$tmp/prev/navio2-float32" --json \
  >"$tmp/r.json" 2>"$tmp/r.err"; rc=$?
check "identify -> regenerate: exit 0, the design passes every check, the package is replaced" "[ $rc -eq 0 ] && python3 -c \"
import json, sys; r = json.load(open('$tmp/prev/regenerate.json'))
ok = r['pass'] and all(not c['newly_fails'] for c in r['conditions']) and r['matrices']['A_b']['entries_changed'] > 0
ok = ok and r['matrices']['B_b']['entries_changed'] > 0 and r['spec'].endswith('regenerate_spec.yaml')
sys.exit(0 if ok else 1)\" || { cat $tmp/r.err; false; }"
check "the regenerated package holds the spec with the identified section and the rest of the spec unchanged" "python3 -c \"
import json, sys
d = json.load(open('$tmp/prev/navio2-float32/design.json'))['spec']['text']; m = open('$tmp/prev/regenerate_spec.yaml').read()
h = open('$tmp/nl/hover_model.yaml').read().split('hover_model:')[1]; o = open('$spec').read()
tail = lambda t: t[t.index('# The paper tunes'):]
sys.exit(0 if d == m and h in m and tail(m) == tail(o) and m.startswith(o[:o.index('hover_model:')]) else 1)\""
# The same section included by the spec instead of copied into it (hover_model: FILE): the design passes
# and design.json records the spec with the section in place, byte for byte what regenerate wrote.
python3 - "$spec" "$tmp/nl/hover_model.yaml" "$tmp/inc.yaml" <<'PY'
import sys
L = open(sys.argv[1]).read().split('\n')
b = next(i for i, l in enumerate(L) if l.startswith('hover_model:'))
e = next(i for i in range(b + 1, len(L)) if L[i] and L[i][0] not in ' #')
while e > b + 1 and (not L[e - 1].strip() or L[e - 1].lstrip().startswith('#')):
    e -= 1
open(sys.argv[3], 'w').write('\n'.join(L[:b] + ['hover_model: ' + sys.argv[2]] + L[e:]))
PY
$amcgen design "$tmp/inc.yaml" --out "$tmp/inc" >/dev/null 2>"$tmp/inc.err"; rc=$?
check "a spec including the identified hover_model.yaml: the design passes; design.json holds the section in place" \
  "[ $rc -eq 0 ] && python3 -c \"
import json, sys; d = json.load(open('$tmp/inc/design.json'))['spec']['text']
sys.exit(0 if d == open('$tmp/prev/regenerate_spec.yaml').read() else 1)\" || { cat $tmp/inc.err; false; }"
echo "  nonlinear plant against the spec's model (identify.json relative_difference):"
python3 -c "
import json; j = json.load(open('$tmp/nl/identify.json'))
for p in j['parameters']:
    if abs(p['spec']) > 0.05: print(f\"    {p['name']:12s} spec {p['spec']:9.4f} identified {p['identified']:9.4f} {100 * p['relative_difference']:+7.2f} %\")"

# 3. Bad logs, from the 85 s check log and for its band (1-15 rad/s): exit 2, the file and the reason.
chk=$tmp/logs/sweep_check_basic_pid.csv
$amcgen identify "$spec" --log "$chk" --out "$tmp/chk" --omega-min 1 >/dev/null 2>"$tmp/chk.err"; rc=$?
check "the check log itself identifies (the corpus's base is a good log)" "[ $rc -eq 0 ] || { cat $tmp/chk.err; false; }"
bad() {  # name, python transformation of the rows (r: header + rows as lists of strings), expected message
  python3 - "$chk" "$tmp/$1.csv" <<PY
import csv, sys
r = list(csv.reader(open(sys.argv[1])))
$2
csv.writer(open(sys.argv[2], 'w'), lineterminator='\n').writerows(r)
PY
  $amcgen identify "$spec" --log "$tmp/$1.csv" --out "$tmp/bad_$1" --omega-min 1 >/dev/null 2>"$tmp/$1.err"; local rc=$?
  check "bad log, $1: exit 2 naming the file and '$3', nothing written" \
    "[ $rc -eq 2 ] && grep -qF '$tmp/$1.csv' $tmp/$1.err && grep -qF '$3' $tmp/$1.err && [ ! -e $tmp/bad_$1 ] || { cat $tmp/$1.err; false; }"
}
bad missing_column "c = r[0].index('u_pit'); r = [x[:c] + x[c + 1:] for x in r]" "u_pit: missing column"
bad too_short "r = r[:3001]" "too short for the lowest frequency"
bad gap "del r[5000:5010]" "a gap or unequal sampling"
bad unequal "r[7000][0] = str(float(r[7000][0]) + 0.003)" "a gap or unequal sampling"
bad not_a_number "r[100][3] = 'x'" "is not a number"
bad never_excited "c = r[0].index('u_yaw'); [x.__setitem__(c, '0.02') for x in r[1:]]" "u_yaw: input"
# u_rol replaced by seeded noise that moved nothing: excited, but no response is coherent with it.
bad incoherent "import random; random.seed(1); c = r[0].index('u_rol'); [x.__setitem__(c, repr(random.gauss(0, 0.05))) for x in r[1:]]" \
  "coherence: the coherence of every response to input"
exit $fail
