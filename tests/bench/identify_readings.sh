#!/usr/bin/env bash
# Which reading of eq. (5) a flight identification returns: the default sweep (design/scenarios/sweep.yaml)
# flown on the nonlinear coupled plant with the spec's arm, once with hover_model.identified_on: vehicle
# (the spec as shipped) and once with identified_on: platform, each identified from its log without the
# simulator's mu_m columns (a flight log has none). Prints, per entry of A_b, B_b above issue 15's
# thresholds, the difference of each identified model from the spec's. A benchmark, not a test: it
# asserts nothing (cli.identify checks the vehicle reading's column).
#   tests/bench/identify_readings.sh [AMCGEN]    (default build/ci/amcgen; about 80 s)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
amcgen=${1:-$root/build/ci/amcgen}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
spec=$root/design/specs/ducted_fan_am.yaml
cp "$spec" "$tmp/vehicle.yaml"
sed 's/^hover_model:.*$/&\n  identified_on: platform/' "$spec" >"$tmp/platform.yaml"
python3 "$root/tests/cli/ident_specs.py" matrices "$spec" "$tmp/truth.json"
for r in vehicle platform; do
  "$amcgen" simulate "$tmp/$r.yaml" --scenario "$root/design/scenarios/sweep.yaml" --out "$tmp/$r" >/dev/null
  log=$tmp/$r/sweep_basic_pid.csv
  cut -d, -f"$(head -1 "$log" | tr ',' '\n' | grep -vn '^mu[0-9]$' | cut -d: -f1 | paste -sd,)" "$log" >"$tmp/$r.csv"
  rm -f "$log"
  "$amcgen" identify "$tmp/$r.yaml" --log "$tmp/$r.csv" --out "$tmp/$r.id" >/dev/null
done
python3 - "$tmp/truth.json" "$tmp/vehicle.id/identify.json" "$tmp/platform.id/identify.json" <<'PY'
import json, sys
h = json.load(open(sys.argv[1]))
v, p = (json.load(open(f)) for f in sys.argv[2:4])
print('| entry | spec | vehicle reading | platform reading |\n|---|---:|---:|---:|')
for m, lim in (('B', 1.0), ('A', 0.05)):
    for i, row in enumerate(h[m][:6]):
        for k, t in enumerate(row):
            if abs(t) > lim:
                name = f"{m}({h['states'][i]},{(h['states'] if m == 'A' else h['inputs'])[k]})"
                print(f"| {name} | {t:.5g} | {100 * (v[m][i][k] / t - 1):+.2f} % | {100 * (p[m][i][k] / t - 1):+.2f} % |")
PY
