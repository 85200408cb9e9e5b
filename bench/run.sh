#!/usr/bin/env bash
# Benchmark matrix: the default Couette cell (nu = 0.4, 2U/H = 2 1/s, e = 0.9,
# mu = 0.02, square bumpy walls, dt = tau/30, skin 0.1 d) at three sizes,
# ours (linear and Walton–Braun + Walton; 1 and 2 threads) against LAMMPS
# (pair_style granular hooke + linear_history, same kn, kt, eta_n, dt, skin;
# 1 and 2 MPI ranks). Timed steps only, after an untimed warm-up from a
# sheared state; LAMMPS starts from our warmed state (data file) and runs
# its own untimed warm-up first. Runs are interleaved and repeated REPS
# times (the machine is shared); bench/summarize.py takes medians.
# Output: bench/out/results.tsv (this run's rows; a file left by an earlier
# run is moved to results.tsv.prev) and a markdown table on stdout.
# Usage: bench/run.sh [REPS=3] [SIZES="1k 30k 250k"]
set -euo pipefail
cd "$(dirname "$0")/.."
reps=${1:-3}
sizes=${2:-1k 30k 250k}
out=bench/out; mkdir -p "$out"
g=target/release/granular
cargo build --release -q
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
base=(scenarios/couette.toml)
dt=$($g check "${base[@]}" | awk '$1 == "dt_s" {print $2}')
eta=$($g check "${base[@]}" --set 'contact.model="linear"' | awk '$1 == "eta_n_kg_per_s" {print $2}')
kn=$($g check "${base[@]}" | awk '$1 == "k1_n_per_m" {print $2}')
kt=$($g check "${base[@]}" | awk '$1 == "kt0_n_per_m" {print $2}')
res=$out/results.tsv
if [[ -f $res ]]; then mv "$res" "$res.prev"; fi
printf 'size\tcode\tmodel\tthreads\tatoms\tsteps\tseconds\tparticle_steps_per_s\tpeak_rss_kib\tstate_hash\tcore_round_trip_ns\n' >"$res"

# size -> geometry overrides, warm-up [s], replication, timed steps
geom() {
  case $1 in
    1k) echo "" ;;
    30k | 250k) echo "--set geometry.length_x_d=64 --set geometry.depth_z_d=32" ;;
  esac
}
warmup() { case $1 in 1k) echo 0.5 ;; *) echo 0.2 ;; esac; }
replic() { case $1 in 250k) echo 3,3 ;; *) echo 1,1 ;; esac; }
steps() { case $1 in 1k) echo 20000 ;; 30k) echo 2000 ;; 250k) echo 1000 ;; esac; }

ours() { # size model threads
  local size=$1 model=$2 t=$3 r
  # shellcheck disable=SC2046
  r=$($g bench "${base[@]}" $(geom "$size") --set "contact.model=\"$model\"" --threads "$t" \
    --warmup "$(warmup "$size")" --replicate "$(replic "$size")" --steps "$(steps "$size")")
  local f
  f() { awk -v k="$1" '$1 == k {print $2}' <<<"$r"; }
  # The slower of the round trips before and after (`-` on one core).
  local rt
  rt=$(awk '$1 == "core_round_trip_ns" {print ($2 > $3 ? $2 : $3)}' <<<"$r")
  printf '%s\tours\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$size" "$model" "$t" "$(f atoms)" \
    "$(f timed_steps)" "$(f seconds)" "$(f particle_steps_per_s)" "$(f peak_rss_kib)" "$(f state_hash)" \
    "${rt:--}" | tee -a "$res"
}

lammps() { # size ranks
  local size=$1 np=$2 n log rss
  n=$(steps "$size")
  log=$out/lammps_${size}_np$np.log
  (cd "$out" && RSS_PREFIX=rss_np$np mpirun -x RSS_PREFIX -np "$np" ../lammps/rank_rss.sh \
    lmp -log "$(basename "$log")" -screen none -in ../lammps/couette.in \
    -var data "start_$size.data" -var dt "$dt" -var kn "$kn" -var eta "$eta" -var kt "$kt" \
    -var mu 0.02 -var U 0.32 -var skin 0.002 -var warm 200 -var steps "$n" -var prof 0 \
    -var H 0.32 -var nzones 16 -var every 240 -var repeat 100 -var proffile none)
  rss=$(cat "$out"/rss_np"$np".* | awk '{s += $2} END {print s}')
  rm -f "$out"/rss_np"$np".*
  awk -v size="$size" -v np="$np" -v rss="$rss" '/^Loop time of/ {t = $4; s = $9; a = $12}
    END {printf "%s\tlammps\tlinear\t%s\t%s\t%s\t%s\t%.4e\t%s\t-\t-\n", size, np, a, s, t, a * s / t, rss}' "$log" | tee -a "$res"
}

for size in $sizes; do
  # The warmed state for LAMMPS (linear model, same warm-up and replication).
  # shellcheck disable=SC2046
  $g bench "${base[@]}" $(geom "$size") --set 'contact.model="linear"' --threads 2 \
    --warmup "$(warmup "$size")" --replicate "$(replic "$size")" --steps 0 \
    --lammps-data "$out/start_$size.data" >/dev/null
  for ((k = 0; k < reps; k++)); do
    for t in 1 2; do
      ours "$size" linear "$t"
      ours "$size" walton_braun "$t"
      lammps "$size" "$t"
    done
  done
done
python3 bench/summarize.py "$res"
