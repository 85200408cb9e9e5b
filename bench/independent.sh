#!/usr/bin/env bash
# Physics check from INDEPENDENT starts (issue 13): our engine (linear model,
# its own packing) and LAMMPS (bench/lammps/couette_lattice.in: lattice start,
# same physics) run the default Couette cell for T simulated seconds in
# parallel (one core each); each detects its own warm-up with MSER-5 and
# averages its y-zone profiles from there; bench/independent.py prints the
# per-zone table (u/U, T* = T/(d gamma_dot)^2, solids fraction) and checks the
# targets |Δu/U| <= 0.05 and |ΔT*|/T* <= 10 % in every zone.
# T must exceed ~75 s: both warm-ups are ~35 s and MSER-5 looks at d <= T/2.
# Usage: bench/independent.sh [T=100] [SEED=4321]   (GRANULAR=binary to skip cargo)
set -euo pipefail
cd "$(dirname "$0")/.."
T=${1:-100}; seed=${2:-4321}
out=bench/out/independent; mkdir -p "$out"
if [ -z "${GRANULAR:-}" ]; then cargo build --release -q; GRANULAR=target/release/granular; fi
g=$GRANULAR
scen=(scenarios/couette.toml --set 'contact.model="linear"')
val() { $g check "${scen[@]}" | awk -v k="$1" '$1 == k {print $2}'; }
dt=$(val dt_s); eta=$(val eta_n_kg_per_s); kn=$(val k1_n_per_m); kt=$(val kt0_n_per_m)
nflow=$(val free_spheres); d=$(val diameter_m); H=$(val h_m); Lx=$(val lx_m); Lz=$(val lz_m)
U=0.32; mu=0.02
steps=$(awk -v t="$T" -v dt="$dt" 'BEGIN {printf "%d", t / dt + 0.5}')
every=$(awk -v dt="$dt" 'BEGIN {printf "%d", 0.01 / dt}')   # a sample per ~0.01 s, as our frames
echo "T = $T s = $steps steps of $dt s; kn $kn eta_n $eta kt $kt; $nflow flow spheres"
/usr/bin/time -f "ours: %e s wall" $g run "${scen[@]}" --set 'run.average_from="steady"' \
  --duration "$T" --threads 1 --no-record --quiet --summary "$out/ours.summary.toml" \
  > "$out/ours.log" 2>&1 &
ours=$!
(cd "$out" && /usr/bin/time -f "LAMMPS: %e s wall" lmp -log lammps.log -screen none \
  -in ../../lammps/couette_lattice.in -var dt "$dt" -var kn "$kn" -var eta "$eta" -var kt "$kt" \
  -var mu "$mu" -var U "$U" -var d "$d" -var Lx "$Lx" -var H "$H" -var Lz "$Lz" \
  -var nflow "$nflow" -var steps "$steps" -var every "$every" -var seed "$seed" -var v0 0.032) \
  2> "$out/lammps.time" &
lmp_pid=$!
wait $ours; wait $lmp_pid
grep -h "wall" "$out/ours.log" "$out/lammps.time" | grep -E "^(ours|LAMMPS):" || true
python3 bench/independent.py "$out/ours.summary.toml" "$out" "$U" "$d" "$H" "$Lx" "$Lz" | tee "$out/compare.md"
