#!/usr/bin/env bash
# Time of `amcgen identify` on one core from the four sweeps of the default scenario
# (design/scenarios/sweep.yaml: 0.1-15 rad/s, 240 s per channel, 396 000 rows at 400 Hz), flown on the
# identified plant of eq. (4), whose truth is the spec's A_b, B_b, identified from a start 30 % away
# from it. Prints the times
# (ROUNDS runs, default 3: the smallest and the median, wall and CPU) and the identified entries
# against the truth with the tolerances of issue 15 (B_b entries above 1 within 5 %, A_b's
# non-kinematic entries above 0.05 within 10 %). A benchmark, not a test: it asserts nothing.
#   tests/bench/identify_bench.sh [AMCGEN]    (default build/ci/amcgen)
set -euo pipefail
root=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
amcgen=${1:-$root/build/ci/amcgen}
rounds=${ROUNDS:-3}
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
spec=$root/design/specs/ducted_fan_am.yaml
py() { /usr/bin/python3 "$@"; }
py "$root/tests/cli/ident_specs.py" perturb "$spec" "$tmp/start.yaml"
py "$root/tests/cli/ident_specs.py" matrices "$spec" "$tmp/truth.json"
echo "simulating design/scenarios/sweep.yaml on the identified plant..."
/usr/bin/time -f "  simulate: %e s wall, %U s CPU" "$amcgen" simulate "$spec" --scenario "$root/design/scenarios/sweep.yaml" \
  --plant identified --out "$tmp/logs" >/dev/null
log=$tmp/logs/sweep_basic_pid.csv
echo "  log: $(($(wc -l <"$log") - 1)) rows, $(du -m "$log" | cut -f1) MB"
pin=(); command -v taskset >/dev/null && pin=(taskset -c 0)
for i in $(seq "$rounds"); do
  /usr/bin/time -o "$tmp/time_$i" -f "%e %U" "${pin[@]}" "$amcgen" identify "$tmp/start.yaml" --log "$log" --out "$tmp/id" >/dev/null
done
cat "$tmp"/time_* | py -c "
import sys, statistics
t = [tuple(map(float, l.split())) for l in sys.stdin]
w, c = [x[0] for x in t], [x[1] for x in t]
print(f'amcgen identify, {len(t)} runs on one core: wall min {min(w):.2f} s, median {statistics.median(w):.2f} s; CPU min {min(c):.2f} s, median {statistics.median(c):.2f} s')"
py - "$tmp/truth.json" "$tmp/id/identify.json" <<'PY'
import json, sys
h, j = json.load(open(sys.argv[1])), json.load(open(sys.argv[2]))
par = {p['name']: p for p in j['parameters']}
print(f"J_ave {j['cost']['average']:.3g} (start {j['cost']['average_start']:.3g}), {j['cost']['evaluations']} evaluations; "
      f"windows {j['spectra']['windows_s']} s")
print('| entry | truth | identified | error | CR bound | tolerance | |\n|---|---:|---:|---:|---:|---:|---|')
for m, lim, tol in (('B', 1.0, 5.0), ('A', 0.05, 10.0)):
    names = h['states'] if m == 'A' else h['inputs']
    for i, row in enumerate(h[m][:6]):
        for k, t in enumerate(row):
            if abs(t) <= lim:
                continue
            n = f"{m}({h['states'][i]},{names[k]})"
            e = 100 * abs(j[m][i][k] / t - 1)
            flag = ' insensitive' if par[n]['insensitive'] else ''
            print(f"| {n} | {t:.5g} | {j[m][i][k]:.5g} | {e:.2f} % | {par[n]['cr_percent']:.3g} % | {tol:g} % | "
                  f"{'ok' if e <= tol else 'OUTSIDE'}{flag} |")
PY
