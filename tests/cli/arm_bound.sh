#!/usr/bin/env bash
# Contracts of `amcgen arm` and `amcgen bound`: exit codes, JSON keys, values with known answers.
set -uo pipefail
amcgen=$1; src=$2; spec=$src/design/specs/ducted_fan_am.yaml
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
json() { python3 -c "import json,sys; d=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# --- amcgen arm ---
$amcgen arm "$spec" --q 0.3,1.1,-0.7 --qd 1.5,-2,3 --qdd 4,-5,6 --json >"$tmp/a.json"; rc=$?
check "arm exits 0" "[ $rc -eq 0 ]"
check "arm has exactly the contract keys" \
  "json $tmp/a.json \"sorted(d)==sorted(['p_e','J_eb','M','C','C_qd','g','tau','f_arm','n_arm'])\""
check "arm shapes: 3-vectors, 3x3 matrices" \
  "json $tmp/a.json \"all(len(d[k])==3 for k in d) and all(len(r)==3 for k in ['J_eb','M','C'] for r in d[k])\""
# tau comes from recursive Newton-Euler; M (composite rigid body), C (Christoffel) and g are
# separate algorithms. Both round at ~eps on terms of ~1 N m here, so they agree to ~1e-15;
# 1e-13 allows ~50 eps of accumulation.
cat >"$tmp/tau.py" <<'EOF'
import json, sys
d = json.load(open(sys.argv[1])); qd = [1.5, -2, 3]; qdd = [4, -5, 6]
M, C, g, tau = d['M'], d['C'], d['g'], d['tau']
err = max(abs(sum(M[i][j] * qdd[j] + C[i][j] * qd[j] for j in range(3)) + g[i] - tau[i]) for i in range(3))
cqd = max(abs(sum(C[i][j] * qd[j] for j in range(3)) - d['C_qd'][i]) for i in range(3))
sym = max(abs(M[i][j] - M[j][i]) for i in range(3) for j in range(3))
print(f"  |M qdd + C qd + g - tau| = {err:.2e}, |C qd - C_qd| = {cqd:.2e}, asym(M) = {sym:.1e}")
sys.exit(0 if err < 1e-13 and cqd < 1e-15 and sym == 0 else 1)
EOF
check "tau = M qdd + C qd + g, C_qd = C qd, M symmetric" "python3 $tmp/tau.py $tmp/a.json"

# Home pose q0 = [0, 90, 0] deg: the arm hangs straight down from the body origin,
# p_e = (0, 0, d1 + a2 + a3) = (0, 0, 0.08 + 0.15 + 0.16); the cos(pi/2) ~ 6e-17 residue times
# the 0.31 m reach is the only error. At rest it pushes the platform down with its weight,
# f_arm = (0, 0, 0.9 kg * 9.81 m/s^2), and it holds no torque about its vertical joint 1.
$amcgen arm "$spec" --q 0,1.5707963267948966,0 --json >"$tmp/h.json"; rc=$?
check "arm at home exits 0" "[ $rc -eq 0 ]"
check "p_e at home is [0, 0, 0.39]" \
  "json $tmp/h.json \"max(abs(a-b) for a,b in zip(d['p_e'],[0,0,0.39]))<1e-15\""
check "f_arm at rest is the arm's weight" \
  "json $tmp/h.json \"max(abs(a-b) for a,b in zip(d['f_arm'],[0,0,0.9*9.81]))<1e-14\""
# With qd = qdd = 0, rne's tau is the gravity torque; the two algorithms round differently on
# terms up to m_arm g reach = 0.9 * 9.81 * 0.39 = 3.4 N m, so 1e-14 (~13 eps of that) bounds it.
check "no motion, no Coriolis: C = 0 and tau = g" \
  "json $tmp/h.json \"all(c==0 for r in d['C'] for c in r) and max(abs(a-b) for a,b in zip(d['tau'],d['g']))<1e-14\""
$amcgen arm "$spec" --q 0,1,0 >"$tmp/t.txt"; rc=$?
check "arm text output exits 0 and shows tau" "[ $rc -eq 0 ] && grep -q '^tau' $tmp/t.txt"

# Bad input: exit 2, a message on stderr naming the problem, nothing on stdout.
bad() {  # name, expected stderr pattern, args...
  local name=$1 pat=$2; shift 2
  $amcgen "$@" >"$tmp/out" 2>"$tmp/err"; local rc=$?
  check "$name exits 2" "[ $rc -eq 2 ]"
  check "$name: nothing on stdout" "[ ! -s $tmp/out ]"
  printf "%s" "$pat" >"$tmp/pat"
  check "$name: message" "grep -qF -f $tmp/pat $tmp/err"
}
bad "wrong joint count" "2 value(s) given, the arm has 3 joints" arm "$spec" --q 0,1
bad "non-number" "'abc' is not a finite number" arm "$spec" --q 0,abc,0
bad "nan speed" "--qd: 'nan' is not a finite number" arm "$spec" --q 0,1,0 --qd 1,nan,0
bad "joint outside its range" "joint 2 = 3 rad is outside its range [0, 2.61799] rad ([0, 150] deg)" \
  arm "$spec" --q 0,3,0
bad "negative joint outside its range" "joint 1 = -2 rad is outside its range" arm "$spec" --q=-2,1,0
bad "missing --q" "--q is required" arm "$spec"
bad "missing spec" "missing.yaml" arm "$tmp/missing.yaml" --q 0,1,0
bad "bound with a bad trim pose" "--q-trim: joint 3" bound "$spec" --q-trim 0,1,1

# --- amcgen bound ---
$amcgen bound "$spec" --json >"$tmp/b.json"; rc=$?
check "bound exits 0" "[ $rc -eq 0 ]"
check "bound has the contract keys" \
  "json $tmp/b.json \"all(k in d for k in ['M','max_norm','relaxation','q_worst','qdd_worst','evaluations'])\""
check "M = 1.2 max_norm, qdd at +-qdd_max = 10, positive evaluations" \
  "json $tmp/b.json \"d['relaxation']==1.2 and abs(d['M']-1.2*d['max_norm'])<=1e-15*d['M'] and all(abs(a)==10 for a in d['qdd_worst']) and d['evaluations']>0 and d['max_norm']>0\""
# Cross-check the two commands: mu_m of eq. (4) rebuilt from `amcgen arm` at the worst case and at the
# trim pose has the reported norm (same rne arithmetic; 1e-12 covers the decimal round trip of q).
# Platform reading: with Table 1's m_b = 4.6 kg and I_b = diag(0.092, 0.283, 0.245) kg m^2. Vehicle
# reading (the default): as accelerations of the composite body, M_id [a_w; a_v] = [dn; df] with M_id
# (6 x 6) from `bound --json` (its mass must be m_total = 5.5 kg; composite_inertia itself is checked
# against the kinetic energy in model.Multibody).
sed 's/^hover_model:.*/hover_model:\n  identified_on: platform/' "$spec" >"$tmp/platform.yaml"
cat >"$tmp/mu.py" <<'EOF'
import json, math, sys
b, w, h = (json.load(open(f)) for f in sys.argv[1:4])
dW = [w['n_arm'][i] - h['n_arm'][i] for i in range(3)] + [w['f_arm'][i] - h['f_arm'][i] for i in range(3)]
if b['identified_on'] == 'platform':
    I = [0.092, 0.283, 0.245]
    mu = [dW[3 + i] / 4.6 for i in range(3)] + [dW[i] / I[i] for i in range(3)]
else:
    assert abs(b['M_id'][5][5] - 5.5) <= 1e-12 * 5.5, b['M_id'][5][5]
    A = [row[:] + [dW[i]] for i, row in enumerate(b['M_id'])]  # Gaussian elimination, partial pivoting
    for c in range(6):
        p = max(range(c, 6), key=lambda r: abs(A[r][c]))
        A[c], A[p] = A[p], A[c]
        for r in range(c + 1, 6):
            f = A[r][c] / A[c][c]
            A[r] = [A[r][k] - f * A[c][k] for k in range(7)]
    a = [0.0] * 6
    for r in range(5, -1, -1):
        a[r] = (A[r][6] - sum(A[r][k] * a[k] for k in range(r + 1, 6))) / A[r][r]
    mu = a[3:] + a[:3]
n = math.sqrt(sum(x * x for x in mu))
print(f"  {b['identified_on']}: ||mu|| from amcgen arm {n:.15g}, bound max_norm {b['max_norm']:.15g}")
sys.exit(0 if abs(n - b['max_norm']) <= 1e-12 * b['max_norm'] else 1)
EOF
for s in "$spec" "$tmp/platform.yaml"; do
  n=$(basename "$s")
  $amcgen bound "$s" --json >"$tmp/b_$n.json"; rc=$?
  qw=$(python3 -c "import json; d=json.load(open('$tmp/b_$n.json')); print(','.join(repr(x) for x in d['q_worst']))")
  aw=$(python3 -c "import json; d=json.load(open('$tmp/b_$n.json')); print(','.join(repr(x) for x in d['qdd_worst']))")
  $amcgen arm "$s" --q="$qw" --qdd="$aw" --json >"$tmp/w.json"; rc2=$?
  check "$n: bound and arm at the worst pose exit 0" "[ $rc -eq 0 ] && [ $rc2 -eq 0 ]"
  check "$n: max_norm matches mu_m rebuilt from amcgen arm" "python3 $tmp/mu.py $tmp/b_$n.json $tmp/w.json $tmp/h.json"
done
check "the vehicle reading's bound is below the platform reading's (a heavier body, the same arm)" \
  "json $tmp/b_platform.yaml.json \"d['M'] > json.load(open('$tmp/b_ducted_fan_am.yaml.json'))['M']\""
$amcgen bound "$spec" >"$tmp/bt.txt"; rc=$?
check "bound text output names M" "[ $rc -eq 0 ] && grep -q 'disturbance bound M = ' $tmp/bt.txt"
exit $fail
