#!/usr/bin/env bash
# The dense case of the benchmark matrix (issue 14): the warmed gravity
# annulus slice (scenarios/annulus.toml: floor, gravity, moving inner wall,
# ~1.5 contacts per free sphere) at 706 atoms and replicated along x (8 x:
# 5648 atoms), ours (linear and Walton–Braun + Walton; 1 and 2 threads)
# against LAMMPS linear (bench/lammps/annulus.in; 1 and 2 MPI ranks) from
# the same warmed state, interleaved REPS times; then the profile check of
# the two codes on the 706-atom state over the timed steps: the bed height
# (95th percentile of z + d/2) and u(y) in the y-zones by the moving wall.
# Output: bench/out/dense.tsv (this run's rows; an earlier run's file is moved
# to dense.tsv.prev), its table (bench/summarize_dense.py) and the
# check on stdout.
# Usage: bench/dense.sh [REPS=1] [COPIES="1 8"]
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-1}
copies=${2:-1 8}
out=bench/out; mkdir -p "$out"
g=${GRANULAR:-target/release/granular}
[[ -n ${GRANULAR:-} ]] || cargo build --release -q
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
base=(scenarios/annulus.toml)
lin=(--set 'contact.model="linear"')
value() { $g check "${base[@]}" "${lin[@]}" | awk -v k="$1" '$1 == k {print $2}'; }
dt=$(value dt_s); eta=$(value eta_n_kg_per_s); kn=$(value k1_n_per_m); kt=$(value kt0_n_per_m)
H=$(value h_m)
warm=2.0; steps=24000; zones=16
res=$out/dense.tsv
if [[ -f $res ]]; then mv "$res" "$res.prev"; fi
printf 'atoms\tcode\tmodel\tthreads\tparticle_steps_per_s\tcontacts_per_free\tcore_round_trip_ns\n' >"$res"

ours() { # copies model threads [extra bench args...]
  local rx=$1 model=$2 t=$3 r
  shift 3
  r=$($g bench "${base[@]}" --set "contact.model=\"$model\"" --threads "$t" --warmup $warm \
    --replicate "$rx,1" --steps $steps "$@")
  f() { awk -v k="$1" '$1 == k {print $2}' <<<"$r"; }
  # The slower of the round trips before and after (`-` on one core).
  local rt
  rt=$(awk '$1 == "core_round_trip_ns" {print ($2 > $3 ? $2 : $3)}' <<<"$r")
  printf '%s\tours\t%s\t%s\t%s\t%s\t%s\n' "$(f atoms)" "$model" "$t" "$(f particle_steps_per_s)" \
    "$(f contacts_per_free)" "${rt:--}" | tee -a "$res"
  bed_ours=$(f bed_height_m)
}

lammps() { # copies ranks
  local rx=$1 np=$2 log=$out/lammps_dense_${1}_np$2.log s
  (cd "$out" && mpirun -np "$np" lmp -log "$(basename "$log")" -screen none \
    -in ../lammps/annulus.in -var data start_dense.data -var rx "$rx" -var dt "$dt" \
    -var kn "$kn" -var eta "$eta" -var kt "$kt" -var mu 0.2 -var U 0.32 -var skin 0.002 \
    -var warm 200 -var steps $steps -var H "$H" -var nzones $zones -var every 240 \
    -var repeat 100 -var proffile "lammps_dense_prof_$rx.txt" -var zfile "lammps_dense_z_$rx.txt")
  # Last "Loop time of T on P procs for N steps with A atoms": the timed run.
  s=$(awk '/^Loop time of/ {t = $4; n = $9; a = $12} END {print t, n, a}' "$log")
  read -r t n a <<<"$s"
  printf '%s\tlammps\tlinear\t%s\t%s\t\t-\n' "$a" "$np" \
    "$(awk -v t="$t" -v n="$n" -v a="$a" 'BEGIN {printf "%.4e", a * n / t}')" | tee -a "$res"
}

# The warmed state for LAMMPS and our profiles over the same steps.
ours 1 linear 1 --lammps-data "$out/start_dense.data" --profiles "$out/ours_dense_prof.txt" \
  --sample-every 240 --samples-per-block 100 >/dev/null
for _ in $(seq "$reps"); do
  for rx in $copies; do
    for t in 1 2; do
      ours "$rx" linear "$t"
      ours "$rx" walton_braun "$t"
      lammps "$rx" "$t"
    done
  done
done
ours 1 linear 1 --profiles "$out/ours_dense_prof.txt" --sample-every 240 --samples-per-block 100 >/dev/null
lammps 1 1 >/dev/null
python3 bench/summarize_dense.py "$res"
python3 - "$out" "$bed_ours" <<'PY'
import sys
out, bed_ours = sys.argv[1], float(sys.argv[2])
def blocks(path, col):
    rows = {}
    for line in open(path):
        f = line.split()
        if line.startswith('#') or len(f) < 4:
            continue
        rows.setdefault(int(f[0]), []).append(float(f[col]))
    return {k: sum(v) / len(v) for k, v in rows.items()}
ours = blocks(f'{out}/ours_dense_prof.txt', 3)
lmp = blocks(f'{out}/lammps_dense_prof_1.txt', 3)
rz = [(float(f[1]), float(f[2])) for f in (l.split() for l in open(f'{out}/lammps_dense_z_1.txt'))
      if len(f) == 3 and f[0].isdigit()]
d = min(r for r, _ in rz) * 2
z = sorted(zz for r, zz in rz if r < 0.6 * d)
bed_lmp = z[min(int(len(z) * 0.95), len(z) - 1)] + d / 2
print(f'bed height [m]: ours {bed_ours:.4f}, LAMMPS {bed_lmp:.4f}')
print('zone  u_x ours [m/s]  u_x LAMMPS [m/s]   (zone 1 touches the moving wall)')
for k in sorted(ours)[:4]:
    print(f'{k:4d}  {ours[k]:14.4f}  {lmp.get(k, float("nan")):16.4f}')
PY
