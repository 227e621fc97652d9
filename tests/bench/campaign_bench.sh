#!/usr/bin/env bash
# Throughput of the robustness campaign (`amcgen campaign`, issue 12 item 6): runs per second per core of
# one campaign process (one core), and the ratio of a run's CPU time to the plain `amcgen simulate` runs of
# the same legs (hover-random with the adaptive platform and the joint PID, contact with the impedance arm,
# the same duration), both as whole commands (design, CSV and plots included) and as their simulation
# loops alone (simulate --json wall_time_s, on an idle core its CPU time).
#   campaign_bench.sh [AMCGEN] [RUNS] [DURATION] [PKG]   (defaults: build/ci/amcgen, 20, 10 s, none)
# With PKG (a generated package with its host build) each run flies the generated controller too.
# A run that diverges ends early: the figure depends on the campaign's pass rate (seed 1 here).
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)
amcgen=${1:-$here/build/ci/amcgen}
runs=${2:-20}
duration=${3:-10}
pkg=${4:-}
spec=$here/design/specs/ducted_fan_am.yaml
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT
measure() {  # prints the CPU seconds of "$@" (its stdout to $tmp/last.out)
  python3 -c '
import resource, subprocess, sys
with open(sys.argv[1], "w") as out:
    subprocess.run(sys.argv[2:], check=True, stdout=out, stderr=subprocess.DEVNULL)
r = resource.getrusage(resource.RUSAGE_CHILDREN)
print(r.ru_utime + r.ru_stime)' "$tmp/last.out" "$@"
}
loop() {  # the simulation loop's own time of the last `simulate --json` (no design, CSV or plots)
  python3 -c "import json; print(json.load(open('$tmp/last.out'))['wall_time_s'])"
}
ctrl=()
[ -n "$pkg" ] && ctrl=(--controller "$pkg")
n_ctrl=$(( ${#ctrl[@]} > 0 ? 2 : 1 ))
camp=$(measure "$amcgen" campaign "$spec" --runs "$runs" --seed 1 --duration "$duration" "${ctrl[@]}" --out "$tmp/c")
hover=$(measure "$amcgen" simulate "$spec" --scenario hover-random --vehicle adaptive --arm pid --duration "$duration" \
  --out "$tmp/s" --json)
hover_loop=$(loop)
contact=$(measure "$amcgen" simulate "$spec" --scenario contact --vehicle adaptive --arm impedance --duration "$duration" \
  --out "$tmp/s" --json)
contact_loop=$(loop)
python3 -c '
import sys
camp, hover, contact, hl, cl = map(float, sys.argv[1:6]); runs, n_ctrl = int(sys.argv[6]), int(sys.argv[7]); d = float(sys.argv[8])
per_run = camp / runs
base, loops = n_ctrl * (hover + contact), n_ctrl * (hl + cl)
print(f"campaign: {runs} runs x {n_ctrl} controller(s) x 2 legs of {d:g} s: {camp:.2f} CPU s, "
      f"{runs / camp:.3f} runs per second per core ({per_run:.3f} CPU s per run)")
print(f"baseline: amcgen simulate hover-random {hover:.3f} CPU s + contact {contact:.3f} CPU s (x {n_ctrl}) = {base:.3f} CPU s"
      f" (their simulation loops alone {hl:.3f} + {cl:.3f} s)")
print(f"ratio: a campaign run costs {per_run / base:.3f} x the plain simulate commands of its legs, "
      f"{per_run / loops:.2f} x their simulation loops")' "$camp" "$hover" "$contact" "$hover_loop" "$contact_loop" "$runs" "$n_ctrl" "$duration"
