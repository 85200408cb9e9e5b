#!/usr/bin/env bash
# Instructions per step of the dense annulus 706 (noise-free, from callgrind):
# ours (linear and Walton–Braun + Walton, 1 thread, counted inside the timed
# steps, after the 2.0 s warm-up of bench/dense.sh) against LAMMPS linear on
# that warmed state (serial; the difference of a short and a long run, so
# its setup cancels). Takes ~10 minutes.
# Needs bench/out/start_dense.data (written by bench/dense.sh).
# Usage: bench/instructions.sh [BIN=target/release/granular]
set -euo pipefail
cd "$(dirname "$0")/.."
g=${1:-target/release/granular}
lin=(--set 'contact.model="linear"')
value() { $g check scenarios/annulus.toml "${lin[@]}" | awk -v k="$1" '$1 == k {print $2}'; }
dt=$(value dt_s); eta=$(value eta_n_kg_per_s); kn=$(value k1_n_per_m); kt=$(value kt0_n_per_m)
H=$(value h_m)
lammps_ir() { # steps: total instructions of a serial LAMMPS run
  local f; f=$(mktemp)
  (cd bench/out && valgrind --tool=callgrind --callgrind-out-file="$f" lmp -log none -screen none \
    -in ../lammps/annulus.in -var data start_dense.data -var rx 1 -var dt "$dt" -var kn "$kn" \
    -var eta "$eta" -var kt "$kt" -var mu 0.2 -var U 0.32 -var skin 0.002 -var warm 200 \
    -var steps "$1" -var H "$H" -var nzones 16 -var every 240 -var repeat 100 \
    -var proffile /dev/null -var zfile /dev/null >/dev/null 2>&1)
  callgrind_annotate "$f" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}'
  rm -f "$f"
}
a=$(lammps_ir 600); b=$(lammps_ir 1800)
awk -v a="$a" -v b="$b" 'BEGIN {printf "lammps_linear Ir/step %.0f\n", (b - a) / 1200}'
printf 'ours_linear '; bench/callgrind.sh "$g" 300 scenarios/annulus.toml --warmup 2.0 --threads 1 "${lin[@]}"
printf 'ours_walton_braun '; bench/callgrind.sh "$g" 300 scenarios/annulus.toml --warmup 2.0 --threads 1
