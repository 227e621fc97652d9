#!/usr/bin/env bash
# Bad inputs of the other commands (issue 14, "bad inputs to handle"): a scenario whose arm pose does
# not fit the spec's arm, scenario lookup (beside the spec, the working tree, the shipped copies in the
# binary), `lyap` on unstable and singular A, `plot` on missing CSVs and columns, `simulate` with a
# duration whose log would not fit in memory or an --out that is a file. Bad input exits 2 with
# "amcgen: FILE:LINE: KEY: why" and writes nothing.
#   bad_inputs.sh AMCGEN SRC
set -uo pipefail
amcgen=$1; src=$2
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
json() { python3 -c "import json,sys; d=json.load(open('$1')); sys.exit(0 if ($2) else 1)"; }
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
spec=$src/design/specs/ducted_fan_am.yaml

# --- the scenario's initial arm pose against the spec's arm (3 joints) ---
pose() {  # NAME Q_DEG: a scenario file whose initial.q_deg (on line 3) is Q_DEG
  printf 'name: %s\nduration: 0.5\ninitial: {position: [0, 0, -1], psi_deg: 0,\n  q_deg: %s}\n' "$1" "$2" >"$tmp/$1.yaml"
}
pose out_of_range '[0, 400, 0]'
pose too_few '[0, 90]'
pose too_many '[0, 90, 0, 0]'
for case in "out_of_range initial.q_deg[1] 400 deg is outside joint 2's range" \
            "too_few initial.q_deg gives 2 joint angle(s), the spec's arm has 3" \
            "too_many initial.q_deg gives 4 joint angle(s), the spec's arm has 3"; do
  read -r name key why <<<"$case"
  $amcgen simulate "$spec" --scenario "$tmp/$name.yaml" --out "$tmp/o_$name" >"$tmp/out" 2>"$tmp/err"; rc=$?
  check "scenario $name: exit 2, 'FILE:4: $key: $why', nothing written" \
    "[ $rc -eq 2 ] && grep -qxF \"amcgen: $tmp/$name.yaml:4: $key: $why\" <(sed 's/ joint(s): give.*//; s/ \[.*//' $tmp/err) && [ ! -e $tmp/o_$name ] && [ ! -s $tmp/out ]"
done

# --- scenario lookup: beside the spec, then ./design/scenarios, then the copies compiled in ---
mkdir -p "$tmp/proj/specs" "$tmp/proj/scenarios" "$tmp/bin" "$tmp/elsewhere"
cp "$spec" "$tmp/proj/specs/vehicle.yaml"
sed 's/^name: .*/name: mine/' "$src/design/scenarios/hover-swing.yaml" >"$tmp/proj/scenarios/mine.yaml"
cp "$amcgen" "$tmp/bin/amcgen"  # a relocated binary, run away from the source tree
(cd "$tmp/elsewhere" && "$tmp/bin/amcgen" simulate "$tmp/proj/specs/vehicle.yaml" --scenario mine --duration 0.25 \
   --out "$tmp/mine" --json >"$tmp/mine.json" 2>"$tmp/mine.err"); rc=$?
check "a scenario beside the spec (SPEC_DIR/../scenarios) is found" "[ $rc -eq 0 ] && json $tmp/mine.json \"d['scenario']=='mine'\""
(cd "$tmp/elsewhere" && "$tmp/bin/amcgen" simulate "$tmp/proj/specs/vehicle.yaml" --scenario contact --duration 0.25 \
   --out "$tmp/shipped" --json >"$tmp/shipped.json" 2>"$tmp/shipped.err"); rc=$?
check "a relocated binary has the shipped scenarios" "[ $rc -eq 0 ] && json $tmp/shipped.json \"d['scenario']=='contact'\""
(cd "$tmp/elsewhere" && "$tmp/bin/amcgen" simulate "$tmp/proj/specs/vehicle.yaml" --scenario nope --out "$tmp/nope" \
   >/dev/null 2>"$tmp/nope.err"); rc=$?
check "an unknown scenario exits 2 and lists the known names, beside-the-spec ones too" \
  "[ $rc -eq 2 ] && grep -q 'no scenario nope.yaml in .*known names: approach-contact, approach-contact-paper, contact, flight, hover-random, hover-swing, mine, sweep, tracking' $tmp/nope.err && [ ! -e $tmp/nope ]"

# --- amcgen lyap ---
printf 'A: [[1, 0], [0, -2]]\n' >"$tmp/unstable.yaml"
$amcgen lyap "$tmp/unstable.yaml" --json >"$tmp/unstable.json" 2>"$tmp/unstable.err"; rc=$?
check "lyap on an unstable A: exit 0 with a warning on stderr" "[ $rc -eq 0 ] && grep -q '^warning: .*A is not stable (spectral abscissa 1)' $tmp/unstable.err"
check "lyap on an unstable A: JSON says stable false, positive_definite false" \
  "json $tmp/unstable.json \"d['stable'] is False and d['positive_definite'] is False and abs(d['P'][0][0] + 0.5) < 1e-15\""
$amcgen lyap "$src/tests/data/cli/matlab_lyap.yaml" --json >"$tmp/stable.json" 2>"$tmp/stable.err"; rc=$?
check "lyap on a stable A: no warning, stable and positive definite" \
  "[ $rc -eq 0 ] && [ ! -s $tmp/stable.err ] && json $tmp/stable.json \"d['stable'] is True and d['positive_definite'] is True\""
printf '# lambda = 1 and -1: lambda_1 + lambda_2 = 0\nA: [[1, 0], [0, -1]]\n' >"$tmp/singular.yaml"
$amcgen lyap "$tmp/singular.yaml" >"$tmp/out" 2>"$tmp/err"; rc=$?
check "lyap with lambda_i + lambda_j = 0: exit 2 naming the file, A's line and the eigenvalues" \
  "[ $rc -eq 2 ] && grep -q \"^amcgen: $tmp/singular.yaml:2: A: no unique P, the Lyapunov equation is singular: eigenvalues lambda_. = (1\" $tmp/err && [ ! -s $tmp/out ]"

# --- amcgen plot ---
printf 't,x,y,z,psi_deg,x_d,y_d,z_d,psi_d_deg\n0,0,0,-1,0,0,0,-1,0\n' >"$tmp/full.csv"
printf 't,x,y,z,psi_deg,y_d,z_d,psi_d_deg\n0,0,0,-1,0,0,-1,0\n' >"$tmp/no_x_d.csv"
printf 't,y,z,psi_deg,x_d,y_d,z_d,psi_d_deg\n0,0,-1,0,0,0,-1,0\n' >"$tmp/no_x.csv"
$amcgen plot flight --run A="$tmp/missing.csv" --out "$tmp/p1.png" >/dev/null 2>"$tmp/err"; rc=$?
check "plot with a missing CSV: exit 2 naming it" "[ $rc -eq 2 ] && grep -q \"^amcgen: $tmp/missing.csv:0: <document>: file does not exist\" $tmp/err && [ ! -e $tmp/p1.png ]"
$amcgen plot flight --run A="$tmp/full.csv" --run B="$tmp/no_x.csv" --out "$tmp/p2.png" >/dev/null 2>"$tmp/err"; rc=$?
check "plot of a CSV without a needed column: exit 2 naming the file and the column" \
  "[ $rc -eq 2 ] && grep -q \"^amcgen: $tmp/no_x.csv:1: x: missing column: plot flight reads t, x, \" $tmp/err && [ ! -e $tmp/p2.png ]"
$amcgen plot flight --run A="$tmp/full.csv" --run B="$tmp/no_x_d.csv" --out "$tmp/p5.png" >/dev/null 2>"$tmp/err"; rc=$?
check "plot: the references come from the first run only (a second run without x_d is fine)" \
  "[ $rc -ne 2 ] && ! grep -q 'missing column' $tmp/err"
$amcgen plot flight --run A="$tmp/no_x_d.csv" --run B="$tmp/full.csv" --out "$tmp/p3.png" >/dev/null 2>"$tmp/err"; rc=$?
check "plot: the first run's missing reference column x_d is named" \
  "[ $rc -eq 2 ] && grep -q \"^amcgen: $tmp/no_x_d.csv:1: x_d: missing column: plot flight reads\" $tmp/err"
$amcgen plot disturbance --run A="$tmp/full.csv" --out "$tmp/p4.png" >/dev/null 2>"$tmp/err"; rc=$?
check "plot disturbance of a CSV without diagnostics: exit 2 naming diag1" \
  "[ $rc -eq 2 ] && grep -q \"^amcgen: $tmp/full.csv:1: diag1: missing column\" $tmp/err"

# --- amcgen simulate: refused before running ---
$amcgen simulate "$spec" --scenario hover-swing --duration 1e9 --out "$tmp/long" >"$tmp/out" 2>"$tmp/err"; rc=$?
check "--duration 1e9: exit 2 with the memory budget, nothing written" \
  "[ $rc -eq 2 ] && grep -q '^amcgen: <command line>:0: --duration: 1e+09 s at 400 Hz is 4e+11 control periods, whose log .* exceeds the 1 GiB memory budget of a run: at most [0-9]* s' $tmp/err && [ ! -e $tmp/long ]"
: >"$tmp/a_file"
$amcgen simulate "$spec" --scenario hover-swing --out "$tmp/a_file" >"$tmp/out" 2>"$tmp/err"; rc=$?
check "--out naming a file: exit 2 before simulating, the file untouched" \
  "[ $rc -eq 2 ] && grep -q \"^amcgen: <command line>:0: --out: '$tmp/a_file' exists and is not a folder\" $tmp/err && [ ! -s $tmp/a_file ] && [ ! -s $tmp/out ]"
$amcgen simulate "$spec" --scenario hover-swing --out "$tmp/a_file/sub" >/dev/null 2>"$tmp/err"; rc=$?
check "--out below a file: exit 2" "[ $rc -eq 2 ] && grep -q \"is not a folder (so '$tmp/a_file/sub' cannot be created)\" $tmp/err"
exit $fail
