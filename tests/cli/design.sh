#!/usr/bin/env bash
# Contracts of `amcgen design` and `amcgen verify`: exit codes, design.json keys, the two shipped specs' verdicts.
set -uo pipefail
amcgen=$1; src=$2
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
json() { python3 -c "import json,sys; d=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

$amcgen design "$src/design/specs/ducted_fan_am.yaml" --out "$tmp/d" >"$tmp/d.out"; rc=$?
check "default spec passes (exit 0)" "[ $rc -eq 0 ]"
check "design.json and design.md written" "[ -s $tmp/d/design.json ] && [ -s $tmp/d/design.md ]"
check "design.json has the contract keys" "json $tmp/d/design.json \"all(k in d for k in ['inner_loop','closed_loop','lyapunov','disturbance_bound','filter','K_des','K_des_why','conditions','discrete','verdict']) and 'K' in d['inner_loop'] and 'A_bc' in d['closed_loop'] and 'B_bc' in d['closed_loop'] and 'P' in d['lyapunov'] and 'residual' in d['lyapunov'] and 'M' in d['disturbance_bound'] and all(k in d['discrete'] for k in ['rate_hz','spectral_radius','stable','gamma_max'])\""
# The arm half (issue 5): tuned gains reported next to the paper's, checked, and confirmed in the
# contact simulation; its checks are part of `conditions` and of the verdict.
check "design.json has the impedance design" "json $tmp/d/design.json \"d['impedance']['source']=='tuned' and len(d['impedance']['K_P'])==3 and len(d['impedance']['axes'])==3 and len(d['impedance']['paper_gains_axes'])==3 and d['impedance']['confirmation']['pass'] and d['impedance']['verdict']=='pass' and d['adaptive_verdict']=='pass'\""
check "the tuned stiffness stays within what the platform holds" "json $tmp/d/design.json \"all(d['impedance']['K_P'][i][i] <= d['impedance']['platform_hold']['K_P_hold'] for i in range(3))\""
check "impedance checks are listed among the conditions" "json $tmp/d/design.json \"any(c['name']=='confirmed in the contact simulation' and c['holds'] for c in d['conditions'])\""
check "design.json reports the linearised contact check and its hold condition" "json $tmp/d/design.json \"d['impedance']['contact_stability']['found'] and d['impedance']['contact_stability']['u_max'] <= 0.6 and any(c['name']=='contact operating point within the platform\\'s hold limit' and c['holds'] for c in d['conditions'])\""
# Issue 13 item 3: the predictor's error feedback (design.json adaptive.predictor_gain, implementation.G_eta)
# and the gate on the coupled loop in contact.
check "design.json has adaptive.predictor_gain and implementation.G_eta (9 x 9, nonzero)" "json $tmp/d/design.json \"d['adaptive']['predictor_gain'] > 0 and len(d['implementation']['G_eta']) == 9 and all(len(r) == 9 for r in d['implementation']['G_eta']) and any(x != 0 for r in d['implementation']['G_eta'] for x in r)\""
check "the coupled loop in contact is a passing check with its rho < 1" "json $tmp/d/design.json \"d['impedance']['contact_stability']['rho'] < 1 and any(c['name']=='coupled loop stable in contact (rho < 1)' and c['holds'] for c in d['conditions'])\""
# Scenario 3 at the paper's geometry is reported, not a check: the platform cannot hold it (issue 13), and
# the report says by how much: the operating point's input over the hold limit, and no condition named for it.
check "design.json and design.md report the paper's geometry: beyond the hold limit, the authority it needs" "json $tmp/d/design.json \"d['impedance']['paper_geometry']['found'] and not d['impedance']['paper_geometry']['holds_input'] and d['impedance']['paper_geometry']['u_max'] > 0.6 and abs(d['impedance']['paper_geometry']['authority_needed'] - d['impedance']['paper_geometry']['u_max'] / 0.6) < 1e-12 and d['verdict'] == 'pass'\" && grep -q \"Scenario 3 at the paper's geometry .*The platform cannot hold it: holding it within 0.6 of the input range needs [0-9.]*x the identified authority\" $tmp/d/design.md"
check "design.md has the impedance section with the paper's gains" "grep -q '## Impedance control of the arm' $tmp/d/design.md && grep -q 'paper (100, 85)' $tmp/d/design.md"
check "verdict pass, every condition holds" "json $tmp/d/design.json \"d['verdict']=='pass' and all(c['holds'] for c in d['conditions']) and all(k in c for c in d['conditions'] for k in ['name','channel','holds','why'])\""
# Positive definite: a Cholesky factorisation of P as read from the JSON must succeed with every pivot
# above 9 eps max_i P_ii (the rounding a 9 x 9 factorisation can add), so a semi-definite P fails.
pd() {  # FILE: exit 0 when design.json's lyapunov.P is symmetric positive definite
  python3 - "$1" <<'PY'
import json, sys
P = json.load(open(sys.argv[1]))['lyapunov']['P']
n = len(P)
if n != 9 or any(P[i][j] != P[j][i] for i in range(n) for j in range(n)): sys.exit(1)
tol = 9 * 2.0**-52 * max(P[i][i] for i in range(n))
L = [[0.0] * n for _ in range(n)]
for j in range(n):
    d = P[j][j] - sum(L[j][k] ** 2 for k in range(j))
    if not d > tol: sys.exit(1)
    L[j][j] = d ** 0.5
    for i in range(j + 1, n): L[i][j] = (P[i][j] - sum(L[i][k] * L[j][k] for k in range(j))) / L[j][j]
PY
}
check "P residual at round-off" "json $tmp/d/design.json \"d['lyapunov']['residual']<1e-14\""
check "P symmetric positive definite (Cholesky of the JSON's P)" "pd $tmp/d/design.json"
check "discrete adaptation stable at the rate" "json $tmp/d/design.json \"d['discrete']['stable'] and d['discrete']['spectral_radius']<1 and d['discrete']['gamma_max']>d['adaptive']['gamma']\""
check "filter channels have num and den" "json $tmp/d/design.json \"len(d['filter']['channels'])==4 and all('num' in c and 'den' in c for c in d['filter']['channels'])\""
plots="loop_singular_values closed_loop_singular_values filter_bode disk_margin"
have_plots() {  # DIR: every .dat (non-empty) and, when gnuplot exists, every PNG, each referenced in design.md
  local d=$1 n
  grep -q '^## Plots' "$d/design.md" || return 1
  for n in $plots filter_hb_inverse_singular_values; do [ -s "$d/plots/$n.dat" ] || return 1; done
  if command -v gnuplot >/dev/null 2>&1; then
    for n in $plots; do [ -s "$d/$n.png" ] && grep -qF "![]($n.png)" "$d/design.md" || return 1; done
  fi
  ! ls "$d" "$d/plots" | grep -q '\.tmp$'
}
check "plots: data, PNGs (when gnuplot exists) and the ## Plots section" "have_plots $tmp/d"
check "plots: the disk margin curve has the 12 columns and the minimum is reported" "awk '!/^#/ {if (NF != 12) bad=1; n++} END {exit bad || n < 400}' $tmp/d/plots/disk_margin.dat && grep -q 'Minimum margin: .* (met)' $tmp/d/design.md"

$amcgen design "$src/design/specs/paper_as_published.yaml" --out "$tmp/p" >"$tmp/p.out"; rc=$?
check "the paper as published fails (exit 1) with a report" "[ $rc -eq 1 ] && [ -s $tmp/p/design.json ] && [ -s $tmp/p/design.md ]"
check "paper: K_des does not exist, and says why" "json $tmp/p/design.json \"d['K_des'] is None and 'singular' in d['K_des_why'] and d['verdict']=='fail'\""
check "paper: C H_b^-1 is improper with the published C(s)" "json $tmp/p/design.json \"any(c['name'].startswith('(23b) C(s) H_b^-1(s) proper') and not c['holds'] for c in d['conditions'])\""
check "paper: a passing proposal with its own conditions" "json $tmp/p/design.json \"d['proposal'] is not None and d['proposal']['verdict']=='pass' and len(d['proposal']['conditions'])>0\""
check "paper: the failing design gets its plots too" "have_plots $tmp/p && grep -q 'C H_b^-1 is not proper' $tmp/p/design.md"

mkdir -p "$tmp/v" && (cd "$tmp/v" && $amcgen verify "$src/design/specs/ducted_fan_am.yaml" --json >"$tmp/v.json"); rc=$?
check "verify exits 0 and writes nothing" "[ $rc -eq 0 ] && [ -z \"\$(ls -A $tmp/v)\" ]"
check "verify prints the conditions" "json $tmp/v.json \"d['verdict']=='pass' and len(d['conditions'])>10\""

printf 'hover_model: {A: [[1]]}\n' >"$tmp/bad.yaml"
$amcgen design "$tmp/bad.yaml" --out "$tmp/b" >/dev/null 2>"$tmp/b.err"; rc=$?
check "invalid spec exits 2 and writes nothing" "[ $rc -eq 2 ] && [ ! -e $tmp/b ] && grep -q 'bad.yaml:' $tmp/b.err"
exit $fail
