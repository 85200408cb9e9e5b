#!/usr/bin/env bash
# Study throughput (issue 11): the same 4-run study (scenarios/intruder.toml,
# 4 seeds x DURATION s, 1 thread a run) with --jobs 1 and --jobs 2, and the
# same 4 runs as separate `granular run --no-record --threads 1` processes
# (the study's own overhead); whole-command wall times, and the two
# aggregates compared byte for byte. Usage: bench/study_scaling.sh [DURATION=10]
set -euo pipefail
shopt -s inherit_errexit
cd "$(dirname "$0")/.."
duration=${1:-10}
g=${GRANULAR:-target/release/granular}
[ -n "${GRANULAR:-}" ] || cargo build --release -q
g=$(realpath "$g")
work=$(mktemp -d); trap 'rm -rf "$work"' EXIT
mkdir -p "$work/studies" && cp -r scenarios "$work/"
cat > "$work/studies/scaling.toml" <<TOML
scenario = "scenarios/intruder.toml"
replicas = 4
duration = $duration
set = ["run.average_from=0.0"]
metrics = ["slip_lower", "intruder.0.rms_vy_over_u"]
TOML
wall() { local t0 t1; t0=$(date +%s.%N); "$@" >/dev/null; t1=$(date +%s.%N); echo "$t1 - $t0" | bc; }
cd "$work"
j1=$(wall "$g" study run studies/scaling.toml --jobs 1 --quiet)
"$g" study collect studies/scaling.toml >/dev/null && cp studies/out/scaling/aggregate.csv a1.csv
rm -rf studies/out
j2=$(wall "$g" study run studies/scaling.toml --jobs 2 --quiet)
"$g" study collect studies/scaling.toml >/dev/null && cp studies/out/scaling/aggregate.csv a2.csv
single=0
for seed in 1 2 3 4; do
  t=$(wall "$g" run scenarios/intruder.toml --duration "$duration" --set seed=$seed \
      --set run.average_from=0.0 --threads 1 --no-record --quiet)
  single=$(echo "$single + $t" | bc)
done
cmp -s a1.csv a2.csv && same=yes || same=no
printf 'jobs 1: %.2f s  jobs 2: %.2f s  speed-up %.3f\n' "$j1" "$j2" "$(echo "$j1 / $j2" | bc -l)"
printf '4 separate runs: %.2f s  study (jobs 1) / separate: %.3f\n' "$single" "$(echo "$j1 / $single" | bc -l)"
echo "aggregate.csv identical for --jobs 1 and 2: $same"
