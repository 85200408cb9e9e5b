#!/usr/bin/env bash
# Issue 15: a trajectory written by LAMMPS, for `granular analyze --table`.
# Runs bench/lammps/intruder_lattice.in (the intruder cell of
# scenarios/intruder.toml with the linear contact model, from a lattice start)
# and writes its intruder trajectory (time, y, v_y, F_y every EVERY steps) to
# OUT; tests/data/lammps_intruder.txt was made with the defaults.
# Usage: bench/lammps_intruder.sh [SAMPLES=4096] [EVERY=24] [OUT=tests/data/lammps_intruder.txt]
#        (GRANULAR=binary to skip cargo)
set -euo pipefail
cd "$(dirname "$0")/.."
samples=${1:-4096}; every=${2:-24}; dest=${3:-tests/data/lammps_intruder.txt}
if [ -z "${GRANULAR:-}" ]; then cargo build --release -q; GRANULAR=${CARGO_TARGET_DIR:-target}/release/granular; fi
scen=(scenarios/intruder.toml --set 'contact.model="linear"')
val() { $GRANULAR check "${scen[@]}" | awk -v k="$1" '$1 == k {print $2}'; }
dt=$(val dt_s); eta=$(val eta_n_kg_per_s); kn=$(val k1_n_per_m); kt=$(val kt0_n_per_m)
d=$(val diameter_m); H=$(val h_m); Lx=$(val lx_m); Lz=$(val lz_m)
nflow=$(( $(val free_spheres) - 1 ))
D=$(awk -v d="$d" 'BEGIN {print 2 * d}')
out=bench/out/lammps_intruder; mkdir -p "$out"
(cd "$out" && lmp -log lammps.log -screen none -in ../../lammps/intruder_lattice.in \
  -var dt "$dt" -var kn "$kn" -var eta "$eta" -var kt "$kt" -var mu 0.02 -var U 0.32 \
  -var d "$d" -var D "$D" -var Lx "$Lx" -var H "$H" -var Lz "$Lz" -var nflow "$nflow" \
  -var steps $((samples * every)) -var every "$every" -var seed 4321 -var v0 0.032)
grep -h "^flow spheres" "$out/lammps.log" | head -1
cp "$out/intruder.txt" "$dest"
echo "$(grep -vc '^#' "$dest") samples every $every steps of $dt s -> $dest"
