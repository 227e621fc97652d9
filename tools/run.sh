#!/usr/bin/env bash
# The README's main command: install what is missing, build, then run the whole chain for a spec
# (default: the paper's vehicle): analysis of the inner loop, `amcgen all` (the adaptive and impedance
# design and its verification, the float32 and fixed32 packages generated, built for the host and
# armhf and proven equivalent: report.md), and the paper's scenarios in simulation with comparison
# plots and RMSE tables. Everything goes to out/<spec>/. A failing design or equivalence stops the run
# (exit 1) after writing its report.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
./tools/build.sh amcgen  # the build tree of tools/test.sh: after it, nothing to build
spec=${1:-design/specs/ducted_fan_am.yaml}
name=$(basename "$spec" .yaml)
dir=out/$name
amcgen=build/ci/amcgen

echo "== all: design (Sec. 3.2: Lyapunov, C(s), conditions (23), discrete implementation), generation,"
echo "   builds for the host and armhf, equivalence (armhf under qemu-arm)"
# A passing run replaces $dir whole; a failing one keeps the previous output and writes its own report
# in $dir/failed (or in $dir when there was none).
$amcgen all "$spec" --out "$dir" || { echo "amcgen all failed: see the report named above"; exit 1; }

echo "== analyze (inner closed loop, eq. (15))"
# Write to a temporary file first: a failed run never replaces a report that passed.
$amcgen analyze "$spec" --json >"$dir/analyze.json.tmp" && mv "$dir/analyze.json.tmp" "$dir/analyze.json"
$amcgen analyze "$spec"

echo "== simulate"
sim() {  # scenario vehicle arm; the summary is kept also for a run that diverged (exit 1)
  local rc=0
  $amcgen simulate "$spec" --scenario "$1" --vehicle "$2" --arm "$3" --out "$dir/$1" --json >"$dir/$1/$2_$3.json.tmp" || rc=$?
  mv "$dir/$1/$2_$3.json.tmp" "$dir/$1/$2_$3.json"
  return $rc
}
# The composite controller of Fig. 3 (planner, platform controller, impedance arm controller): each
# scenario with the basic and the adaptive platform loop.
for sc in hover-swing flight hover-random tracking; do
  mkdir -p "$dir/$sc"
  sim "$sc" basic impedance
  sim "$sc" adaptive impedance
  $amcgen plot flight --run BC="$dir/$sc/${sc}_basic_impedance.csv" --run AC="$dir/$sc/${sc}_adaptive_impedance.csv" \
    --out "$dir/$sc/${sc}_BC_vs_AC.png"
done
$amcgen plot disturbance --run AC="$dir/hover-swing/hover-swing_adaptive_impedance.csv" \
  --out "$dir/hover-swing/fig8_estimation_error.png"
# Fig. 9: the wall of Sec. 3.4.2 with the ordinary joint PID (OC) and the impedance controller (IC).
mkdir -p "$dir/contact" "$dir/approach-contact"
sim contact adaptive impedance
sim contact adaptive pid || true  # the ordinary PID is expected to lose the contact (Fig. 9)
$amcgen plot contact --run IC="$dir/contact/contact_adaptive_impedance.csv" --run OC="$dir/contact/contact_adaptive_pid.csv" \
  --out "$dir/contact/fig9_IC_vs_OC.png"
# Scenario 3 (Figs. 17-18): approach the wall, then extend the arm into contact.
sim approach-contact adaptive impedance || echo "approach-contact: the contact was lost in simulation (see the README)"
# Will the contact hold? The loops of the wall scenarios linearised at their contact points
# (amcgen contact, sim/contact_stability.h); exit 1 when a mode grows or the platform cannot hold.
echo "== contact stability (the coupled loop linearised at its contact point)"
for sc in contact approach-contact approach-contact-paper; do
  $amcgen contact "$spec" --scenario "$sc" | tee "$dir/contact_stability_$sc.txt" || true
done

echo "== RMSE tables (layout of the paper's Tables 3-4)"
python3 - "$dir" <<'EOF' | tee "$dir/rmse_tables.md"
import json, sys, os
d = sys.argv[1]
cols = ['x_b', 'y_b', 'z_b', 'phi', 'theta', 'psi']
for sc in ['hover-swing', 'flight', 'hover-random', 'tracking']:
    print(f"\n{sc} | x_b (m) | y_b (m) | z_b (m) | phi (deg) | theta (deg) | psi (deg)\n---|---|---|---|---|---|---")
    rows = {}
    for v in ['basic', 'adaptive']:
        r = json.load(open(os.path.join(d, sc, f'{v}_impedance.json')))['rmse']
        rows[v] = r
        print(f"{v} | " + " | ".join(f"{r[c]:.4f}" for c in cols))
    print("reduction | " + " | ".join(f"{100 * (1 - rows['adaptive'][c] / rows['basic'][c]):.0f} %" for c in cols))
print("\ncontact (Fig. 9) | first impact (N) | contact peaks (N) | diverged | final end-effector error (m)\n---|---|---|---|---")
for arm, label in [('impedance', 'IC'), ('pid', 'OC')]:
    r = json.load(open(os.path.join(d, 'contact', f'adaptive_{arm}.json')))
    peaks = ", ".join(f"{p:.2f}" for p in r['contact']['peaks_N'][:6])
    print(f"{label} | {r['contact']['first_impact_N']:.2f} | {peaks} | {r['diverged']} | {r['end_effector']['final_error_m']:.4f}")
import csv, math
r = json.load(open(os.path.join(d, 'approach-contact', 'adaptive_impedance.json')))
t0 = r['contact']['first_contact_s']
# The end effector against its earth-frame reference p_b + R_nb(Phi) ^b p_e,d over the first 5 s of
# contact (the paper's Fig. 17 window), whatever happens later.
dev = [0.0, 0.0, 0.0]
for row in csv.DictReader(open(r['csv'])):
    t = float(row['t'])
    if t < t0 or t > t0 + 5.0:
        continue
    f, th, ps = (math.radians(float(row[k])) for k in ('phi_deg', 'theta_deg', 'psi_deg'))
    cf, sf, ct, st, cp, sp = math.cos(f), math.sin(f), math.cos(th), math.sin(th), math.cos(ps), math.sin(ps)
    R = [[cp * ct, cp * st * sf - sp * cf, cp * st * cf + sp * sf],
         [sp * ct, sp * st * sf + cp * cf, sp * st * cf - cp * sf],
         [-st, ct * sf, ct * cf]]
    b = [float(row[k]) for k in ('xe_d_b', 'ye_d_b', 'ze_d_b')]
    for i, (pe, pb) in enumerate([('xe', 'x'), ('ye', 'y'), ('ze', 'z')]):
        ref = float(row[pb]) + sum(R[i][j] * b[j] for j in range(3))
        dev[i] = max(dev[i], abs(float(row[pe]) - ref))
lost = f"lost at {r['diverged_why'].split('at t = ')[-1]}" if r['diverged'] else "not lost"
print(f"\napproach-contact (scenario 3): arrived at {r['approach_done_s']:.2f} s, first contact at {t0:.2f} s, "
      f"first impact {r['contact']['first_impact_N']:.2f} N, {lost}; over the first 5 s of contact "
      f"max |x_e - x_e,d| = {dev[0]:.4f} m, max |z_e - z_e,d| = {dev[2]:.4f} m (paper: 0.02, 0.03 m)")
EOF
echo "== the two readings of eq. (5) (hover_model.identified_on) side by side with Tables 3-4"
# The same scenarios with the spec's other reading (vehicle <-> platform), the paper's published RMSEs
# beside them and the ratio simulation / paper per entry.
other=$dir/other_reading
mkdir -p "$other"
python3 - "$spec" "$other/spec.yaml" <<'EOF'
import re, sys
text = open(sys.argv[1]).read()
m = re.search(r'^  identified_on: *(\w+)', text, re.M)
mine = m.group(1) if m else 'vehicle'
theirs = 'platform' if mine == 'vehicle' else 'vehicle'
if m:
    text = text[:m.start(1)] + theirs + text[m.end(1):]
else:
    text = re.sub(r'^hover_model:.*$', lambda h: h.group(0) + '\n  identified_on: ' + theirs, text, count=1, flags=re.M)
open(sys.argv[2], 'w').write(text)
print(f"spec reading: {mine}; other reading: {theirs} ({sys.argv[2]})")
EOF
for sc in hover-random tracking; do
  mkdir -p "$other/$sc"
  for v in basic adaptive; do
    $amcgen simulate "$other/spec.yaml" --scenario "$sc" --vehicle "$v" --arm impedance --out "$other/$sc" --json \
      >"$other/$sc/${v}_impedance.json" || true
  done
done
python3 - "$dir" "$spec" <<'EOF' | tee "$dir/readings_tables.md"
import json, os, re, sys
d, spec = sys.argv[1], sys.argv[2]
m = re.search(r'^  identified_on: *(\w+)', open(spec).read(), re.M)
mine = m.group(1) if m else 'vehicle'
theirs = 'platform' if mine == 'vehicle' else 'vehicle'
cols = ['x_b', 'y_b', 'z_b', 'phi', 'theta', 'psi']
# Paper Tables 3 and 4 (scenarios 1 and 2), columns as cols (m and deg).
paper = {'hover-random': {'basic': [0.0320, 0.1305, 0.0272, 1.6484, 0.7839, 2.8236],
                          'adaptive': [0.0176, 0.0252, 0.0126, 1.0476, 0.6448, 0.6304]},
         'tracking': {'basic': [0.2324, 0.2944, 0.0399, 1.9523, 1.3520, 2.8339],
                      'adaptive': [0.1837, 0.1735, 0.0187, 1.9606, 1.7468, 0.5584]}}
for sc, table in [('hover-random', 'Table 3'), ('tracking', 'Table 4')]:
    print(f"\n{sc} ({table}) | x_b (m) | y_b (m) | z_b (m) | phi (deg) | theta (deg) | psi (deg)\n---|---:|---:|---:|---:|---:|---:")
    for v in ['basic', 'adaptive']:
        print(f"paper {v} | " + " | ".join(f"{x:.4f}" for x in paper[sc][v]))
        for reading, base in [(mine, d), (theirs, os.path.join(d, 'other_reading'))]:
            r = json.load(open(os.path.join(base, sc, f'{v}_impedance.json')))
            sim = [r['rmse'][c] for c in cols]
            tag = ' (diverged)' if r['diverged'] else ''
            print(f"{v}, {reading}{tag} | " + " | ".join(f"{x:.4f}" for x in sim))
            print(f"ratio to paper | " + " | ".join(f"{x / p:.2f}" for x, p in zip(sim, paper[sc][v])))
EOF
echo "wrote $dir/"
