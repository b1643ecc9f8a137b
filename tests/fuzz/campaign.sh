#!/usr/bin/env bash
# A long fuzzing campaign (README, "Fuzzing"): one process, nice'd, the libFuzzer
# targets in turn for ROUND seconds each until TOTAL seconds have passed. Each
# target keeps its corpus in WORK_DIR/<target>/corpus (first filled by merging
# the repository's seeds), crashes/timeouts/OOMs go to WORK_DIR/<target>/artifacts
# (a finding does not stop the campaign: the next round starts), and the numbers
# libFuzzer prints are summed per target at the end.
#   tests/fuzz/campaign.sh BUILD_DIR WORK_DIR TOTAL_SECONDS [ROUND_SECONDS]
# BUILD_DIR: a build with SBMPC_BUILD_FUZZERS=ON and clang (e.g. build/clang).
set -uo pipefail
build=$1 work=$2 total=$3 round=${4:-600}
src=$(cd "$(dirname "$0")/../.." && pwd)
data=$src/tests/data
declare -A seeds=(
  [scenario]="$data/fuzz/scenario $data/malformed $data/cli $data/scenarios"
  [controls]="$data/fuzz/controls $data/malformed/controls $data/cli"
)
targets=(scenario controls)
mkdir -p "$work"
for t in "${targets[@]}"; do
  mkdir -p "$work/$t/corpus" "$work/$t/artifacts"
  if [ ! -e "$work/$t/merged" ]; then
    # shellcheck disable=SC2086
    nice -n 10 "$build/tests/fuzz/fuzz_$t" -merge=1 -timeout=20 -rss_limit_mb=2048 -max_len=16384 \
      "$work/$t/corpus" ${seeds[$t]} >"$work/$t/merge.log" 2>&1 && touch "$work/$t/merged"
  fi
done
end=$((SECONDS + total))
k=0
while [ $SECONDS -lt $end ]; do
  t=${targets[$((k % ${#targets[@]}))]}
  left=$((end - SECONDS))
  budget=$((left < round ? left : round))
  log=$work/$t/round-$k.log
  nice -n 10 "$build/tests/fuzz/fuzz_$t" -max_total_time=$budget -timeout=5 -rss_limit_mb=2048 -max_len=16384 \
    -dict="$src/tests/fuzz/$t.dict" -print_final_stats=1 -artifact_prefix="$work/$t/artifacts/" \
    "$work/$t/corpus" >"$log" 2>&1
  echo "round $k: $t exit $? $(grep -h 'stat::number_of_executed_units' "$log")"
  k=$((k + 1))
done
echo "campaign: ${total} s"
for t in "${targets[@]}"; do
  execs=$(grep -h 'stat::number_of_executed_units' "$work/$t"/round-*.log 2>/dev/null | awk '{s += $2} END {print s + 0}')
  new=$(grep -h 'stat::new_units_added' "$work/$t"/round-*.log 2>/dev/null | awk '{s += $2} END {print s + 0}')
  echo "$t: executions $execs, new units $new, corpus $(ls "$work/$t/corpus" | wc -l) files," \
       "findings $(ls "$work/$t/artifacts" | wc -l) ($(ls "$work/$t/artifacts" | tr '\n' ' '))"
  grep -h -o 'cov: [0-9]* ft: [0-9]*' "$(ls -t "$work/$t"/round-*.log | head -1)" | tail -1 | sed "s/^/$t at the end: /"
done
