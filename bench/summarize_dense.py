#!/usr/bin/env python3
"""The dense matrix of bench/out/dense.tsv (written by bench/dense.sh) as markdown.

Speed ratios against LAMMPS are ratios of medians; two-thread ratios pair
each 2-thread run with the last 1-thread run of the same code and model
before it (the same round of dense.sh), and are split by the placement of
the host's two vCPUs that the 2-thread run saw (`core_round_trip_ns`).
"""
import statistics
import sys
from collections import defaultdict

# A round trip below this [ns] is the host's fast placement (~75-130 ns);
# the slow one is ~400-490 ns (BENCHMARKS.md, session 23).
FAST_NS = 250

rows = [l.rstrip("\n").split("\t") for l in open(sys.argv[1])][1:]
rates = defaultdict(list)
contacts = defaultdict(list)
# (atoms, code, model) -> [(2t / 1t, round trip of the 2t run)]
pairs = defaultdict(list)
last_one = {}
for atoms, code, model, threads, ps, cpf, *rt in rows:
    key = (int(atoms), code, model)
    rate = float(ps)
    rates[key + (int(threads),)].append(rate)
    if cpf:
        contacts[key].append(float(cpf))
    if threads == "1":
        last_one[key] = rate
    elif key in last_one:
        ns = float(rt[0]) if rt and rt[0] not in ("", "-") else float("nan")
        pairs[key].append((rate / last_one[key], ns))


def med(v):
    return statistics.median(v) if v else float("nan")


def ratios(key, fast=None):
    """Median 2t / 1t of `key`'s rounds: all, or those of one placement."""
    r = [x for x, ns in pairs.get(key, [])
         if fast is None or (ns == ns and (ns < FAST_NS) == fast)]
    return f"{med(r):.2f} ({len(r)})" if r else "-"


print("| atoms | contacts / free (linear, W–B) | linear / LAMMPS | W–B / LAMMPS linear "
      "| linear 2t / 1t: all, fast, slow | W–B 2t / 1t: all, fast, slow | LAMMPS 2 / 1 |")
print("|---:|---:|---:|---:|---|---|---:|")
for atoms in sorted({k[0] for k in rates}):
    lin, wb = (atoms, "ours", "linear"), (atoms, "ours", "walton_braun")
    lmp1 = med(rates.get((atoms, "lammps", "linear", 1), []))
    lmp2 = med(rates.get((atoms, "lammps", "linear", 2), []))
    cells = [
        f"{med(contacts.get(lin, [])):.2f}, {med(contacts.get(wb, [])):.2f}",
        f"{med(rates.get(lin + (1,), [])) / lmp1:.2f}",
        f"{med(rates.get(wb + (1,), [])) / lmp1:.2f}",
        ", ".join(ratios(lin, f) for f in (None, True, False)),
        ", ".join(ratios(wb, f) for f in (None, True, False)),
        f"{lmp2 / lmp1:.2f}",
    ]
    print(f"| {atoms} | " + " | ".join(cells) + " |")
print(f"\nfast: the 2-thread run's core round trip below {FAST_NS} ns; n in brackets")
