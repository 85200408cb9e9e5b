#!/usr/bin/env bash
# Physics check: the engine (linear model) and LAMMPS start from the same
# sheared state (engine t = WARM s) and run 1 s more, then both average
# y-zone profiles (16 zones over the gap, a sample every 240 steps, blocks of
# 100 samples = 24000 steps ~ 0.5 s) for BLOCKS blocks; compare_profiles.py
# prints u_x/U and T/(d^2 gamma_dot^2) with block standard errors.
# Usage: bench/profiles.sh [BLOCKS=16] [WARM=2.0]
set -euo pipefail
cd "$(dirname "$0")/.."
blocks=${1:-16}; warm=${2:-2.0}
out=bench/out; mkdir -p "$out"
g=target/release/granular
cargo build --release -q
scen=(scenarios/couette.toml --set 'contact.model="linear"')
dt=$($g check "${scen[@]}" | awk '$1 == "dt_s" {print $2}')
eta=$($g check "${scen[@]}" | awk '$1 == "eta_n_kg_per_s" {print $2}')
transient=$(awk -v dt="$dt" 'BEGIN {printf "%d", 1.0 / dt + 0.5}')
timed=$((blocks * 24000))
# Engine: one run from packing; the state at `warm` s is also written for LAMMPS.
$g bench "${scen[@]}" --threads 1 --warmup "$warm" --steps $((transient + timed)) \
  --lammps-data "$out/profile_start.data" --profiles "$out/profile_engine.txt" \
  --profile-skip-steps "$transient" --sample-every 240 --samples-per-block 100 | tee "$out/profile_engine.log"
# LAMMPS from that state: 1 s transient, then the same sampling.
(cd "$out" && lmp -log profile_lammps.log -screen none -in ../lammps/couette.in \
  -var data profile_start.data -var dt "$dt" -var kn 1.16e5 -var eta "$eta" \
  -var kt "$(awk 'BEGIN {printf "%.10e", 1.16e5 * 2 / 7}')" -var mu 0.02 -var U 0.32 \
  -var skin 0.002 -var warm "$transient" -var steps "$timed" -var prof 1 \
  -var H 0.32 -var nzones 16 -var every 240 -var repeat 100 -var proffile profile_lammps.txt)
# ave/chunk blocks end at multiples of 24000 absolute steps: drop a first
# block that would reach back into the transient (none does for these numbers).
python3 bench/compare_profiles.py "$out/profile_engine.txt" "$out/profile_lammps.txt" 0.32 0.02 2.0 \
  | tee "$out/profile_compare.md"
