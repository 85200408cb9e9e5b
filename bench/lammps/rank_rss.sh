#!/usr/bin/env bash
# Runs one MPI rank under /usr/bin/time, writing its peak RSS [KiB] to
# $RSS_PREFIX.<rank> (bench/run.sh sums the ranks).
exec /usr/bin/time -f 'maxrss_kib %M' -o "${RSS_PREFIX:-rss}.${OMPI_COMM_WORLD_RANK:-0}" "$@"
