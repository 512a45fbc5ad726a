#!/usr/bin/env bash
# The tiny two-chain campaign through a real one-node Slurm (scripts/slurm-local.sh) and on
# this machine: the runs.csv figures (all but the wall times and particle-steps/s) must be equal.
# Exit 77 (ctest: skipped) when the cluster cannot start here.
#   slurm_campaign.sh COUETTE CAMPAIGN SLURM_LOCAL_SH WORKDIR
set -uo pipefail
exe=$1 campaign=$2 slurm_local=$3 work=$4
skip() { echo "SKIP: $*"; exit 77; }
[ "$(id -u)" -eq 0 ] || skip "needs root to start slurmd"
command -v slurmctld >/dev/null || skip "slurm-wlm not installed (apt-get install slurm-wlm munge)"
export COUETTE_SLURM_DIR=$work/cluster
rm -rf "$work"; mkdir -p "$work"
up=$("$slurm_local" up 2>&1) || skip "Slurm does not start: $up"
eval "$(echo "$up" | grep '^export SLURM_CONF=')"
trap '"$slurm_local" down' EXIT
fail() { echo "FAIL: $*"; for f in "$work"/slurm/*/*/log.txt; do echo "== $f"; tail -5 "$f"; done; exit 1; }

"$exe" campaign "$campaign" --out "$work/slurm" --slurm --time 00:10:00 || fail "submission"
# Each job has a --dependency=afterok on its predecessor.
[ "$(grep -c . "$work"/slurm/*/V_*/submitted.json | wc -l)" -eq 4 ] || fail "not 4 jobs submitted"
"$exe" campaign "$campaign" --out "$work/local" --quiet || fail "local campaign"
for _ in $(seq 600); do
  st=$("$exe" campaign "$campaign" --out "$work/slurm" --status)
  echo "$st" | grep -q "4 done, 0 running, 0 queued, 0 failed" && break
  echo "$st" | grep -Eq ' [1-9][0-9]* failed;' && fail "a job failed: $st"
  sleep 0.5
done
echo "$st"
echo "$st" | grep -q "4 done" || fail "jobs did not finish in time: $st"
grep -q "slurm" "$work/slurm/a/V_0.5/started.json" || fail "the run was not started by a Slurm job"
"$exe" campaign "$campaign" --out "$work/slurm" --report --quiet || fail "report"
results() { awk -F, 'BEGIN{OFS=","} {NF-=3; print}' "$1"; }
if ! diff <(results "$work/slurm/report/runs.csv") <(results "$work/local/report/runs.csv"); then
  fail "Slurm and local runs.csv differ"
fi
for r in a/V_1 a/V_0.5 b/V_1 b/V_0.5; do
  cmp "$work/slurm/$r/profiles.csv" "$work/local/$r/profiles.csv" || fail "$r profiles differ"
done
echo "Slurm campaign equals the local one: $(($(wc -l <"$work/local/report/runs.csv") - 1)) runs"
