#!/usr/bin/env python3
"""Medians of bench/out/results.tsv (written by bench/run.sh) as markdown tables."""
import statistics
import sys
from collections import defaultdict

rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])][1:]
runs = defaultdict(list)
for size, code, model, threads, atoms, steps, secs, ps, rss, h, *rt in rows:
    # The core round trip [ns] (a column since session 23; `-` for LAMMPS).
    rt = float(rt[0]) if rt and rt[0] not in ("", "-") else float("nan")
    runs[(size, code, model, int(threads))].append((float(ps), int(float(rss)), h, int(atoms), rt))

# A round trip below this [ns] is the host's fast placement of the two
# vCPUs (~75-130 ns); the slow one is ~400-490 ns (BENCHMARKS.md, session 23).
FAST_NS = 250


def med(key, i=0):
    v = [r[i] for r in runs.get(key, [])]
    return statistics.median(v) if v else float("nan")


sizes = [s for s in ["1k", "30k", "250k"] if any(k[0] == s for k in runs)]
cols = [("ours", "linear", 1), ("ours", "linear", 2), ("ours", "walton_braun", 1),
        ("ours", "walton_braun", 2), ("lammps", "linear", 1), ("lammps", "linear", 2)]
names = ["ours linear 1t", "ours linear 2t", "ours Walton 1t", "ours Walton 2t",
         "LAMMPS 1 rank", "LAMMPS 2 ranks"]
print("Particle-steps per second (median of %s runs each)\n" % ", ".join(
    sorted({str(len(v)) for v in runs.values()})))
print("| size | atoms | " + " | ".join(names) + " |")
print("|---|---:|" + "---:|" * len(names))
for s in sizes:
    atoms = next(r[3] for k, v in runs.items() if k[0] == s for r in v)
    print(f"| {s} | {atoms} | " + " | ".join(f"{med((s,) + c):.3e}" for c in cols) + " |")
print("\nRatios\n")
print("| size | linear 1t / LAMMPS 1 | Walton 1t / LAMMPS 1 | linear 2t / 1t | Walton 2t / 1t "
      "| LAMMPS 2 / 1 | linear 2t / LAMMPS 2 | bit-identical 1t = 2t (linear, Walton) |")
print("|---|---:|---:|---:|---:|---:|---:|---|")
for s in sizes:
    L1 = med((s, "lammps", "linear", 1))
    L2 = med((s, "lammps", "linear", 2))
    o = {c: med((s,) + c) for c in cols}
    same = []
    for m in ["linear", "walton_braun"]:
        h1 = {r[2] for r in runs.get((s, "ours", m, 1), [])}
        h2 = {r[2] for r in runs.get((s, "ours", m, 2), [])}
        same.append("yes" if h1 and h1 == h2 and len(h1) == 1 else f"NO {h1} {h2}")
    print(f"| {s} | {o[cols[0]] / L1:.2f} | {o[cols[2]] / L1:.2f} | {o[cols[1]] / o[cols[0]]:.2f} "
          f"| {o[cols[3]] / o[cols[2]]:.2f} | {L2 / L1:.2f} | {o[cols[1]] / L2:.2f} | {', '.join(same)} |")
print("\nOurs 2t / 1t by the placement of the 2t run (core round trip below or above "
      f"{FAST_NS} ns; the k-th 2t run against the k-th 1t run; n in brackets)\n")
print("| size | linear, fast | linear, slow | Walton, fast | Walton, slow |")
print("|---|---:|---:|---:|---:|")
for s in sizes:
    cells = []
    for m in ["linear", "walton_braun"]:
        one, two = runs.get((s, "ours", m, 1), []), runs.get((s, "ours", m, 2), [])
        for fast in (True, False):
            # NaN (no round trip recorded) is in neither class.
            r = [b[0] / a[0] for a, b in zip(one, two) if b[4] == b[4] and (b[4] < FAST_NS) == fast]
            cells.append(f"{statistics.median(r):.2f} ({len(r)})" if r else "-")
    print(f"| {s} | " + " | ".join(cells) + " |")
print("\nPeak RSS [MiB] (ours: VmHWM of the process; LAMMPS: sum over ranks of max RSS)\n")
print("| size | " + " | ".join(names) + " |")
print("|---|" + "---:|" * len(names))
for s in sizes:
    print(f"| {s} | " + " | ".join(f"{med((s,) + c, 1) / 1024:.1f}" for c in cols) + " |")
if "30k" in sizes and "250k" in sizes:
    print("\nPer-particle cost 250k / 30k (1.00 = linear in N)\n")
    for c, n in zip(cols, names):
        print(f"- {n}: {med(('30k',) + c) / med(('250k',) + c):.3f}")
