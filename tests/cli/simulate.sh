#!/usr/bin/env bash
# Contracts of `amcgen simulate`: exit codes, JSON keys, the CSV's header, determinism, refusals.
set -uo pipefail
amcgen=$1; src=$2; spec=$src/design/specs/ducted_fan_am.yaml
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
json() { python3 -c "import json,sys; d=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

# 3 s of hover-swing: short enough for CI, long enough for the arm to swing.
$amcgen simulate "$spec" --scenario hover-swing --duration 3 --out "$tmp/a" --json >"$tmp/a.json"; rc=$?
check "simulate exits 0" "[ $rc -eq 0 ]"
chan="['x_b','y_b','z_b','phi','theta','psi']"
check "simulate has the contract keys" "json $tmp/a.json \"all(k in d for k in ['rmse','max_abs_dev','contact','diverged','diverged_why','wall_time_s','sim_time_s','realtime_factor','plant_rate_hz','csv','plots'])\""
check "rmse and max_abs_dev name the six channels" "json $tmp/a.json \"all(sorted(d[k])==sorted($chan) for k in ['rmse','max_abs_dev'])\""
check "contact keys" "json $tmp/a.json \"sorted(d['contact'])==['first_contact_s','first_impact_N','impacts','max_force_N','peaks_N']\""
check "hover-swing does not diverge" "json $tmp/a.json \"d['diverged'] is False and d['diverged_why']==''\""
# sim_time_s is plant steps / plant rate: 3 s exactly up to the rounding of the sum.
check "3 s simulated, plant at >= 1000 Hz" "json $tmp/a.json \"abs(d['sim_time_s']-3)<1e-9 and d['plant_rate_hz']>=1000 and d['realtime_factor']>0\""
check "errors are finite and small for a hover" "json $tmp/a.json \"all(0<=d['max_abs_dev'][k]<1 for k in ['x_b','y_b','z_b']) and all(d['rmse'][k]<=d['max_abs_dev'][k] for k in $chan)\""
csv=$tmp/a/hover-swing_basic_pid.csv
check "the CSV is where the report says" "json $tmp/a.json \"d['csv']=='$csv'\" && [ -s $csv ]"
header="t,x,y,z,phi_deg,theta_deg,psi_deg,u,v,w,p,q,r,x_d,y_d,z_d,psi_d_deg,u_alt,u_rol,u_pit,u_yaw,q1,q2,q3,q1_d,q2_d,q3_d,tau1,tau2,tau3,xe,ye,ze,xe_b,ye_b,ze_b,xe_d_b,ye_d_b,ze_d_b,fx,fy,fz,mu1,mu2,mu3,mu4,mu5,mu6,mu7,mu8,mu9"
check "the CSV header names every column" "[ \"\$(head -n1 $csv)\" = '$header' ]"
# 400 Hz controller: one row per period.
check "one row per control period" "[ \$(wc -l <$csv) -eq 1201 ]"
check "no temporary files left" "[ -z \"\$(find $tmp/a -name '*.tmp')\" ]"
if command -v gnuplot >/dev/null; then
  check "a PNG per plot" "json $tmp/a.json \"len(d['plots'])>=1 and all(open(p,'rb').read(8)==bytes([137,80,78,71,13,10,26,10]) for p in d['plots'])\""
fi

$amcgen simulate "$spec" --scenario hover-swing --duration 3 --out "$tmp/b" >"$tmp/b.txt"; rc=$?
check "a second run exits 0 and prints a summary" "[ $rc -eq 0 ] && grep -q 'RMSE' $tmp/b.txt"
check "two runs give byte-identical CSVs" "cmp -s $csv $tmp/b/hover-swing_basic_pid.csv"

$amcgen simulate "$spec" --scenario no-such-scenario --out "$tmp/c" >"$tmp/out" 2>"$tmp/err"; rc=$?
check "unknown scenario exits 2" "[ $rc -eq 2 ]"
check "unknown scenario names the file" "grep -q 'no-such-scenario.yaml' $tmp/err"
check "unknown scenario writes nothing" "[ ! -e $tmp/c ] && [ ! -s $tmp/out ]"
$amcgen simulate "$spec" --scenario hover-swing --vehicle nonsense --out "$tmp/c" >/dev/null 2>"$tmp/err"; rc=$?
check "--vehicle nonsense exits 2" "[ $rc -eq 2 ] && [ ! -e $tmp/c ]"
$amcgen simulate "$spec" --scenario hover-swing --arm nonsense --out "$tmp/c" >/dev/null 2>&1; rc=$?
check "--arm nonsense exits 2" "[ $rc -eq 2 ] && [ ! -e $tmp/c ]"
for d in 0 -1 nan; do
  $amcgen simulate "$spec" --scenario hover-swing --duration $d --out "$tmp/c" >/dev/null 2>&1; rc=$?
  check "--duration $d exits 2" "[ $rc -eq 2 ] && [ ! -e $tmp/c ]"
done
# Sec. 3.4.2, Fig. 9: the ordinary joint PID (OC) against the impedance controller (IC) on a
# 10000 N/m wall that vanishes at 6 s, the platform on the adaptive loop. The paper: OC's impact
# exceeds 20 N and the contact goes unstable; IC's first impact is below 5 N, the force decays, and
# the end effector settles at its reference once the wall is gone. Measured (README): OC's contact
# force climbs to 44 N and the platform is lost at 5.5 s; IC 2.4 N first impact, 0.6 N later, final
# error 0.3 mm. The thresholds are the paper's figures; the measured values sit well away from them.
$amcgen simulate "$spec" --scenario contact --vehicle adaptive --arm pid --out "$tmp/oc" --json >"$tmp/oc.json"; rc=$?
check "contact with the ordinary PID runs (exit 1: it diverges)" "[ $rc -eq 1 ] && [ -s $tmp/oc.json ]"
check "OC: the contact force exceeds 20 N" "json $tmp/oc.json \"d['contact']['max_force_N'] > 20\""
check "OC: the contact loses stability" "json $tmp/oc.json \"d['diverged']\""
$amcgen simulate "$spec" --scenario contact --vehicle adaptive --arm impedance --out "$tmp/ic" --json >"$tmp/ic.json"; rc=$?
check "contact with the impedance controller runs and stays stable" "[ $rc -eq 0 ] && json $tmp/ic.json \"not d['diverged']\""
check "IC: the first impact is at most 5 N, and so is every later one" "json $tmp/ic.json \"0 < d['contact']['first_impact_N'] <= 5 and d['contact']['max_force_N'] <= 5\""
check "IC: later contact peaks stay below the first" "json $tmp/ic.json \"all(p <= d['contact']['peaks_N'][0] for p in d['contact']['peaks_N'][1:])\""
check "IC: the end effector settles at its reference after the wall vanishes (within 1 cm)" "json $tmp/ic.json \"d['end_effector']['final_error_m'] < 0.01\""
# The adaptive loop against the basic one on the arm's disturbance alone (hover-swing, the whole
# 40 s scenario the goal is stated on). Goal (issue 4; paper Table 3: 81 % and ~50 %): the adaptive
# loop reduces the y_b RMSE by at least 80 % and the x_b and z_b RMSE by at least 50 %.
$amcgen simulate "$spec" --scenario hover-swing --vehicle basic --out "$tmp/hb" --json >"$tmp/hb.json"; rc1=$?
$amcgen simulate "$spec" --scenario hover-swing --vehicle adaptive --out "$tmp/ha" --json >"$tmp/ha.json"; rc2=$?
check "adaptive hover-swing runs" "[ $rc1 -eq 0 ] && [ $rc2 -eq 0 ]"
reduction() {  # CHANNEL GOAL: 1 - adaptive/basic RMSE >= GOAL; prints the measured reduction
  python3 - "$tmp/hb.json" "$tmp/ha.json" "$1" "$2" <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))['rmse'][sys.argv[3]]
a = json.load(open(sys.argv[2]))['rmse'][sys.argv[3]]
r = 1 - a / b
print(f"  {sys.argv[3]}: basic {b:.4f}, adaptive {a:.4f}, reduction {100 * r:.1f} % (goal {100 * float(sys.argv[4]):.0f} %)")
sys.exit(0 if r >= float(sys.argv[4]) else 1)
PY
}
check "adaptive reduces the y_b RMSE by >= 80 %" "reduction y_b 0.8"
check "adaptive reduces the x_b RMSE by >= 50 %" "reduction x_b 0.5"
check "adaptive reduces the z_b RMSE by >= 50 %" "reduction z_b 0.5"
check "the adaptive CSV logs mu_hat" "head -1 $tmp/ha/hover-swing_adaptive_pid.csv | grep -q diag9"
$amcgen simulate "$tmp/missing.yaml" --scenario hover-swing --out "$tmp/c" >/dev/null 2>&1; rc=$?
check "missing spec exits 2 and writes nothing" "[ $rc -eq 2 ] && [ ! -e $tmp/c ]"

# amcgen contact (sim/contact_stability.h): scenario 3 is stable with the default spec's predictor error
# feedback (exit 0); with the paper's predictor (adaptive.predictor_gain: 0) it has a growing 13 Hz mode
# (README), exit 1 with the JSON still written.
$amcgen contact "$spec" --scenario approach-contact --json >"$tmp/cs.json" 2>"$tmp/cs.err"; rc=$?
check "contact on scenario 3 exits 0 (every mode decays)" "[ $rc -eq 0 ]"
check "contact JSON: found, stable, rho < 1" "json $tmp/cs.json \"d['found'] and d['stable'] and d['rho']<1\""
sed 's/^  predictor_gain: [0-9.]* /  predictor_gain: 0 /' "$spec" >"$tmp/paper_predictor.yaml"
$amcgen contact "$tmp/paper_predictor.yaml" --scenario approach-contact --json >"$tmp/ct.json" 2>"$tmp/ct.err"; rc=$?
check "paper's predictor: contact on scenario 3 exits 1 (a mode grows)" "[ $rc -eq 1 ]"
check "paper's predictor: contact JSON: found, not stable, rho > 1, the slowest mode near 13 Hz" "json $tmp/ct.json \"d['found'] and not d['stable'] and d['rho']>1 and 12<d['modes'][0]['frequency_hz']<14 and all(k in d['operating_point'] for k in ['p_b','q','tau','u_b','force_N','penetration_m'])\""
# A scenario whose joints keep moving has no operating point: exit 2, named.
$amcgen contact "$spec" --scenario hover-swing >/dev/null 2>"$tmp/cm.err"; rc=$?
check "contact on a scenario with moving joints exits 2 naming the key" "[ $rc -eq 2 ] && grep -q 'joints' $tmp/cm.err"
exit $fail
