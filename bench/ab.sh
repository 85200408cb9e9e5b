#!/usr/bin/env bash
# Side-by-side A/B timing: runs `granular bench ARGS...` with two binaries,
# alternating A, B, A, B ... REPS times each, and prints each run and the
# medians of particle_steps_per_s (the machine is shared: alternate, repeat).
# With METRIC=cpu, the figure per CPU second of the stepping thread
# (meaningful for --threads 1; ignores time lost to other processes).
# With METRIC=quiet, the rate of each run's 10th-percentile run of steps
# (the quiet_steps_per_s line: a shared host's bursts left out, any thread count).
# Each run's line: a or b, the rate, the state hash, the core round trips.
# Usage: [METRIC=cpu|quiet] bench/ab.sh BIN_A BIN_B REPS ARGS...
set -euo pipefail
a=$1; b=$2; reps=$3; shift 3
ra=(); rb=()
for ((k = 0; k < reps; k++)); do
  for which in a b; do
    bin=$a; [[ $which == b ]] && bin=$b
    out=$("$bin" bench "$@")
    if [[ ${METRIC:-wall} == cpu ]]; then
      r=$(awk '/^thread_cpu_s/ {print $6}' <<<"$out" | tr -d ')')
    elif [[ ${METRIC:-wall} == quiet ]]; then
      r=$(awk '/^quiet_steps_per_s/ {print $2}' <<<"$out")
    else
      r=$(awk '/^particle_steps_per_s/ {print $2}' <<<"$out")
    fi
    h=$(awk '/^state_hash/ {print $2}' <<<"$out")
    # The core round trips before and after (empty on one thread): the
    # host's placement of the two threads (fast below ~250 ns).
    rt=$(awk '/^core_round_trip_ns/ {print $2, $3}' <<<"$out")
    echo "$which $r $h $rt"
    if [[ $which == a ]]; then ra+=("$r"); else rb+=("$r"); fi
  done
done
median() { printf '%s\n' "$@" | sort -g | awk '{v[NR]=$1} END {print (NR%2 ? v[(NR+1)/2] : (v[NR/2]+v[NR/2+1])/2)}'; }
ma=$(median "${ra[@]}"); mb=$(median "${rb[@]}")
echo "median A $ma  median B $mb  B/A $(awk -v a="$ma" -v b="$mb" 'BEGIN {printf "%.3f", b/a}')"
