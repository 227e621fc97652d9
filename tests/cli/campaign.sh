#!/usr/bin/env bash
# Contracts of `amcgen campaign` and `amcgen campaign-merge` (issue 12 item 6): an unsharded campaign of the
# reference and the generated controller (the float32 package of the cli_all_packages fixture); the same
# campaign in two shards run as independent processes under GNU parallel and as a Slurm array job
# (tools/campaign_slurm.sh) on a single-node Slurm this test starts on localhost (munged, slurmctld and
# slurmd with a slurm.conf in a temporary folder, stopped at the end), each merged into a campaign.json
# byte-identical to the unsharded one; a run replayed alone gives its line again; the merge refuses
# shards that do not make one campaign.
#   campaign.sh AMCGEN SRC OUT   (OUT: the cli_all_packages fixture of all.sh)
set -uo pipefail
amcgen=$1; src=$2; out=$3
fail=0
check() { if eval "$2"; then echo "ok: $1"; else echo "FAIL: $1"; fail=1; fi; }
tmp=$(mktemp -d)
daemons=()
stop() {
  for p in "${daemons[@]}"; do kill "$p" 2>/dev/null; done
  for p in "${daemons[@]}"; do wait "$p" 2>/dev/null; done
  rm -rf "$tmp"
}
trap stop EXIT
spec=$src/design/specs/ducted_fan_am.yaml
pkg=$out/navio2-float32
# 4 runs of 6 s legs: the contact leg touches the wall at ~4.5 s and keeps it until the end.
opts=(--seed 5 --duration 6 --controller "$pkg")
runs=4

start=$(date +%s.%N)
$amcgen campaign "$spec" --runs $runs "${opts[@]}" --out "$tmp/one" >"$tmp/one.out" 2>"$tmp/one.err"; rc=$?
echo "unsharded: $(python3 -c "print(round($(date +%s.%N) - $start, 2))") s; $(cat $tmp/one.err)"
check "the unsharded campaign exits 0 and writes its shard, campaign.json, campaign.md and the plot" \
  "[ $rc -eq 0 ] && [ -s $tmp/one/shard-1-of-1.jsonl ] && [ -s $tmp/one/campaign.json ] && [ -s $tmp/one/campaign.md ] &&
   [ -s $tmp/one/campaign_scores.png ] || { cat $tmp/one.out $tmp/one.err; false; }"
check "campaign.json: every run once, both controllers, pass rates the runs' passes, samples inside the ranges" "python3 -c \"
import json, sys
j = json.load(open('$tmp/one/campaign.json'))
h, runs, s = j['campaign'], j['runs'], j['summary']
ok = [r['run'] for r in runs] == list(range($runs)) and h['controllers'] == ['reference', 'generated'] and h['seed'] == 5
for c in h['controllers']:
    passed = sum(r['controllers'][c]['pass'] for r in runs)
    ok = ok and s[c]['passed'] == passed and s[c]['pass_rate'] == passed / $runs
    for leg in h['legs']:
        ok = ok and s[c]['legs'][leg]['passed'] == sum(r['controllers'][c]['legs'][leg]['pass'] for r in runs)
rg = h['ranges']
inside = lambda x, r: r[0] <= x <= r[1]
for r in runs:
    p = r['sample']
    ok = ok and inside(p['payload_kg'], rg['payload_kg']) and inside(p['input_delay_s'], rg['input_delay_s'])
    ok = ok and inside(p['k_wall_N_m'], rg['k_wall_N_m_log_uniform']) and all(inside(f, rg['link_mass_factor']) for f in p['link_mass_factor'])
    ok = ok and len(p['hover_factor']) == 24 and all(inside(f, rg['hover_factor']) for f in p['hover_factor'].values())
for c in h['controllers']:
    print('  ' + c, s[c]['passed'], '/', $runs, {l: v['failed'] for l, v in s[c]['legs'].items()})
sys.exit(0 if ok else 1)\""
check "every leg's verdict is its figures against the header's criteria; the arm reached the wall in every run" "python3 -c \"
import json, sys
j = json.load(open('$tmp/one/campaign.json'))
c, ok = j['campaign']['criteria'], True
for r in j['runs']:
    for name, x in r['controllers'].items():
        for leg, v in x['legs'].items():
            p_max, a_max = (c['contact_position_max_m'], c['contact_attitude_max_deg']) if leg == 'contact' else (c['hover_position_max_m'], c['hover_attitude_max_deg'])
            want = (['diverged'] if v['diverged'] else []) + (['position'] if v['max_position_error_m'] > p_max else []) + \\
                   (['attitude'] if v['max_attitude_error_deg'] > a_max else [])
            if leg == 'contact':
                want += (['contact_made'] if v['first_contact_s'] < 0 else []) + \\
                        (['contact_kept'] if v['first_contact_s'] >= 0 and v['contact_kept_fraction'] < c['contact_kept_min'] else []) + \\
                        (['force'] if v['max_force_N'] > c['F_max_N'] else [])
                ok = ok and v['first_contact_s'] > 0
            ok = ok and v['failed'] == want and v['pass'] == (not want)
        ok = ok and x['pass'] == all(v['pass'] for v in x['legs'].values())
sys.exit(0 if ok else 1)\""
check "the generated float32 controller's figures are within 5 % of the reference's in every leg of every run" "python3 -c \"
import json, sys
bad = []
for r in json.load(open('$tmp/one/campaign.json'))['runs']:
    for leg in ('hover', 'contact'):
        a, b = r['controllers']['reference']['legs'][leg], r['controllers']['generated']['legs'][leg]
        for k in ('max_position_error_m', 'max_attitude_error_deg'):
            if abs(a[k] - b[k]) > 0.05 * abs(a[k]): bad.append((r['run'], leg, k, a[k], b[k]))
print('  ', bad or 'all within 5 %')
sys.exit(0 if not bad else 1)\""

# The worst reference run replayed alone gives its line of the shard file again.
replay=$(python3 -c "import json; print(json.load(open('$tmp/one/campaign.json'))['summary']['reference']['worst'][0]['replay'])")
worst=$(python3 -c "import json; print(json.load(open('$tmp/one/campaign.json'))['summary']['reference']['worst'][0]['run'])")
# shellcheck disable=SC2086
${replay/#amcgen/$amcgen} >"$tmp/replay.json" 2>"$tmp/replay.err"; rc=$?
check "the worst run's replay command (amcgen campaign SPEC --seed S --run I ...) prints its line of the shard file" \
  "[ $rc -eq 0 ] && [ \"\$(sed -n $((worst + 2))p $tmp/one/shard-1-of-1.jsonl)\" = \"\$(cat $tmp/replay.json)\" ] || { cat $tmp/replay.err; false; }"

# Two shards as independent processes under GNU parallel, then the merge.
parallel --halt now,fail=1 "$amcgen" campaign "$spec" --runs $runs "${opts[@]}" --shard {}/2 --out "$tmp/par" \
  ::: 1 2 >"$tmp/par.out" 2>&1; rc=$?
check "two shards under GNU parallel exit 0, each writing only its shard file" \
  "[ $rc -eq 0 ] && [ -s $tmp/par/shard-1-of-2.jsonl ] && [ -s $tmp/par/shard-2-of-2.jsonl ] && [ ! -e $tmp/par/campaign.json ] || { cat $tmp/par.out; false; }"
$amcgen campaign-merge "$tmp/par" >"$tmp/merge.out" 2>&1; rc=$?
check "campaign-merge of the two shards: campaign.json byte-identical to the unsharded run's" \
  "[ $rc -eq 0 ] && cmp $tmp/one/campaign.json $tmp/par/campaign.json || { cat $tmp/merge.out; false; }"

# Merge refusals: exit 2 naming the fault, nothing written.
mkdir -p "$tmp/bad1" "$tmp/bad2" "$tmp/bad3"
cp "$tmp/par/shard-1-of-2.jsonl" "$tmp/bad1/"
$amcgen campaign-merge "$tmp/bad1" >"$tmp/bad1.out" 2>&1; rc=$?
check "campaign-merge with a shard missing: exit 2 naming it" \
  "[ $rc -eq 2 ] && grep -q 'shard 2 of 2 is missing' $tmp/bad1.out && [ ! -e $tmp/bad1/campaign.json ]"
cp "$tmp/par/shard-1-of-2.jsonl" "$tmp/bad2/"
sed '1s/"seed":5/"seed":6/' "$tmp/par/shard-2-of-2.jsonl" >"$tmp/bad2/shard-2-of-2.jsonl"
$amcgen campaign-merge "$tmp/bad2" >"$tmp/bad2.out" 2>&1; rc=$?
check "campaign-merge of shards of different seeds: exit 2 (another campaign)" \
  "[ $rc -eq 2 ] && grep -q 'another campaign' $tmp/bad2.out && [ ! -e $tmp/bad2/campaign.json ]"
cp "$tmp/par/shard-1-of-2.jsonl" "$tmp/bad3/"
{ cat "$tmp/par/shard-2-of-2.jsonl"; sed -n 2p "$tmp/par/shard-2-of-2.jsonl"; } >"$tmp/bad3/shard-2-of-2.jsonl"
$amcgen campaign-merge "$tmp/bad3" >"$tmp/bad3.out" 2>&1; rc=$?
check "campaign-merge with a run twice: exit 2 naming the run" \
  "[ $rc -eq 2 ] && grep -q 'appears twice' $tmp/bad3.out && [ ! -e $tmp/bad3/campaign.json ]"
$amcgen campaign "$spec" --runs $runs --seed 5 --shard 3/2 --out "$tmp/bad4" >"$tmp/bad4.out" 2>&1; rc=$?
check "--shard 3/2: exit 2, nothing written" "[ $rc -eq 2 ] && grep -q 'shard' $tmp/bad4.out && [ ! -e $tmp/bad4 ]"

# A single-node Slurm on localhost: munged with its own key and socket, slurmctld and slurmd on free ports,
# everything in $tmp/slurm; the array job of tools/campaign_slurm.sh, then the merge.
sl=$tmp/slurm
mkdir -p "$sl/state" "$sl/spool" && chmod 700 "$sl"
slurm_start() {
  for t in mungekey munged slurmctld slurmd sbatch sinfo; do
    command -v $t >/dev/null || { echo "no $t: install the Debian packages munge and slurm-wlm (tools/deps.sh)"; return 1; }
  done
  mungekey --create --keyfile="$sl/munge.key" || return 1
  munged -F -f --socket="$sl/munge.sock" --key-file="$sl/munge.key" --pid-file="$sl/munged.pid" \
    --log-file="$sl/munged.log" --seed-file="$sl/munged.seed" >"$sl/munged.out" 2>&1 &
  daemons+=($!)
  read -r ctld_port d_port < <(python3 -c "
import socket
s = [socket.socket() for _ in range(2)]
for x in s: x.bind(('127.0.0.1', 0))
print(*[x.getsockname()[1] for x in s])")
  # The node as slurmd -C sees it (CPUs, sockets, cores, memory), named localhost.
  node=$(slurmd -C | head -1 | sed -e 's/^NodeName=[^ ]* //' -e 's/ UpTime.*//')
  cat >"$sl/slurm.conf" <<EOF
ClusterName=amcgen-test
SlurmctldHost=$(hostname -s)(127.0.0.1)
SlurmUser=root
SlurmdUser=root
SlurmctldPort=$ctld_port
SlurmdPort=$d_port
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$sl/munge.sock
StateSaveLocation=$sl/state
SlurmdSpoolDir=$sl/spool
SlurmctldPidFile=$sl/slurmctld.pid
SlurmdPidFile=$sl/slurmd.pid
SlurmctldLogFile=$sl/slurmctld.log
SlurmdLogFile=$sl/slurmd.log
MailProg=/bin/true
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
ReturnToService=2
MpiDefault=none
NodeName=localhost NodeAddr=127.0.0.1 $node State=UNKNOWN
PartitionName=campaign Nodes=localhost Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF=$sl/slurm.conf
  for i in $(seq 50); do [ -S "$sl/munge.sock" ] && break; sleep 0.1; done
  slurmctld -D -f "$SLURM_CONF" >"$sl/slurmctld.out" 2>&1 &
  daemons+=($!)
  slurmd -D -N localhost -f "$SLURM_CONF" >"$sl/slurmd.out" 2>&1 &
  daemons+=($!)
  for i in $(seq 100); do
    [ "$(sinfo -h -n localhost -o %T 2>/dev/null)" = idle ] && return 0
    sleep 0.2
  done
  echo "the node did not become idle in 20 s:"; tail -5 "$sl/slurmctld.log" "$sl/slurmd.log" "$sl/munged.out"
  return 1
}
start=$(date +%s.%N)
slurm_start >"$tmp/slurm_start.out" 2>&1; rc=$?
check "a single-node Slurm (munged, slurmctld, slurmd) starts on localhost" "[ $rc -eq 0 ] || { cat $tmp/slurm_start.out; false; }"
sbatch --wait --array=1-2 --output="$sl/task-%a.out" "$src/tools/campaign_slurm.sh" "$amcgen" "$spec" $runs 5 "$tmp/slu" \
  --duration 6 --controller "$pkg" >"$tmp/sbatch.out" 2>&1; rc=$?
echo "slurm: $(python3 -c "print(round($(date +%s.%N) - $start, 2))") s from the start of the daemons to the job's end"
check "the array job of tools/campaign_slurm.sh (SLURM_ARRAY_TASK_ID -> --shard) completes: one shard per task" \
  "[ $rc -eq 0 ] && [ -s $tmp/slu/shard-1-of-2.jsonl ] && [ -s $tmp/slu/shard-2-of-2.jsonl ] || { cat $tmp/sbatch.out $sl/task-*.out; tail -5 $sl/slurmd.log; false; }"
$amcgen campaign-merge "$tmp/slu" >"$tmp/smerge.out" 2>&1; rc=$?
check "campaign-merge of the Slurm shards: campaign.json byte-identical to the unsharded run's" \
  "[ $rc -eq 0 ] && cmp $tmp/one/campaign.json $tmp/slu/campaign.json || { cat $tmp/smerge.out; false; }"
SLURM_ARRAY_TASK_ID='' bash "$src/tools/campaign_slurm.sh" "$amcgen" "$spec" $runs 5 "$tmp/nos" >"$tmp/nos.out" 2>&1; rc=$?
check "tools/campaign_slurm.sh outside an array job: exit 2 saying so" "[ $rc -eq 2 ] && grep -q 'not a Slurm array task' $tmp/nos.out"
exit $fail
