#!/usr/bin/env bash
# Instructions per timed step (reproducible on a shared machine): runs
# `granular bench ARGS...` under callgrind, counting only inside timed_step.
# Valgrind has no AVX-512, so the engine runs its 4-lane (AVX) path here.
# Usage: bench/callgrind.sh BIN STEPS ARGS...   (prints Ir / step)
set -euo pipefail
bin=$1; steps=$2; shift 2
out=$(mktemp)
valgrind --tool=callgrind --callgrind-out-file="$out" --toggle-collect='*timed_step*' \
  "$bin" bench "$@" --steps "$steps" >/dev/null 2>&1
ir=$(callgrind_annotate "$out" 2>/dev/null | awk '/PROGRAM TOTALS/ {gsub(",", "", $1); print $1}')
rm -f "$out"
echo "$ir $steps" | awk '{printf "Ir/step %.0f\n", $1 / $2}'
