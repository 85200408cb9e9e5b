#!/usr/bin/env python3
"""Independent-start comparison (issue 13): our engine vs LAMMPS.

LAMMPS side (files of bench/lammps/couette_lattice.in in LDIR): MSER-5
(White 1997, as src/analysis/steady_state.rs: batch means of 5 samples,
d* minimising MSER(d) over d <= n/2, not reached if d* lies in the last 5 %
of that range) on the same series our engine uses: flow kinetic energy, the
slips at one diameter from each wall (zone profile interpolated) and the
shear force on each wall; steady time = the latest. Averages start at the
first 0.5 s mark at or after it (as ours), over per-sample zone profiles:
u = <vx>, T = sum_a (<v_a^2> - <v_a>^2) / 3 (deviation from the sample's
zone mean, as ours), solids fraction from exact sphere-slab volumes.
Ours: [steady_state] and [long_term] of the engine's summary TOML.
Usage: independent.py SUMMARY.toml LDIR U d H Lx Lz
"""
import math
import sys
import tomllib

NZ, BATCH, MARGIN, SNAP = 16, 5, 0.05, 0.5


def mser5(x):
    """Truncation index in samples, or None (not steady)."""
    y = [sum(x[i:i + BATCH]) / BATCH for i in range(0, len(x) - BATCH + 1, BATCH)]
    n = len(y)
    half = n // 2
    best, arg, s, q = math.inf, 0, 0.0, 0.0
    c = sum(y) / n
    stat = [0.0] * (half + 1)
    for d in range(n - 1, -1, -1):
        s += y[d] - c
        q += (y[d] - c) ** 2
        if d <= half:
            m = n - d
            stat[d] = max(q - s * s / m, 0.0) / (m * m)
    for d, v in enumerate(stat):
        if v < best:
            best, arg = v, d
    return arg * BATCH if arg < half - math.ceil(MARGIN * half) else None


def read_prof(path):
    """[(step, [(count, vx, vy, vz, vx2, vy2, vz2)] * NZ)]"""
    out, cur = [], None
    for line in open(path):
        if line.startswith("#"):
            continue
        f = line.split()
        if len(f) == 3:
            cur = (int(f[0]), [])
            out.append(cur)
        else:
            cur[1].append([float(v) for v in f[2:]])
    return out


def read_dump_y(path):
    """{step: [y]}"""
    out, lines = {}, open(path).read().split("\n")
    i = 0
    while i < len(lines) and lines[i].startswith("ITEM: TIMESTEP"):
        step, n = int(lines[i + 1]), int(lines[i + 3])
        out[step] = [float(v) for v in lines[i + 9:i + 9 + n]]
        i += 9 + n
    return out


def slab(yc, r, a, b):
    t1, t2 = max(a, yc - r) - yc, min(b, yc + r) - yc
    f = lambda t: r * r * t - t ** 3 / 3.0
    return math.pi * (f(t2) - f(t1)) if t2 > t1 else 0.0


def interp(c, v, y):
    k = next((i for i, ci in enumerate(c) if ci > y), len(c) - 1)
    k = min(max(k, 1), len(c) - 1)
    return v[k - 1] + (y - c[k - 1]) / (c[k] - c[k - 1]) * (v[k] - v[k - 1])


def mean_se(x, blocks=10):
    m = sum(x) / len(x)
    b = len(x) // blocks
    bm = [sum(x[i * b:(i + 1) * b]) / b for i in range(blocks)]
    return m, math.sqrt(sum((v - m) ** 2 for v in bm) / (blocks - 1) / blocks)


def main():
    summ, ldir = sys.argv[1], sys.argv[2]
    U, d, H, Lx, Lz = map(float, sys.argv[3:8])
    ts = [[float(v) for v in l.split()] for l in open(f"{ldir}/ts.txt") if not l.startswith("#")]
    prof = read_prof(f"{ldir}/prof.txt")
    assert len(prof) == len(ts), "ts.txt and prof.txt sample counts differ"
    w, tscale = H / NZ, (d * 2 * U / H) ** 2
    cen = [(k + 0.5) * w for k in range(NZ)]
    times = [r[1] for r in ts]
    ux = [[z[1] for z in p[1]] for p in prof]
    series = {
        "kinetic energy": [r[2] for r in ts],
        "slip lower": [(-U - interp(cen, u, d)) / -U for u in ux],
        "slip upper": [(U - interp(cen, u, H - d)) / U for u in ux],
        "wall 0 shear force": [r[3] for r in ts],
        "wall 1 shear force": [r[5] for r in ts],
    }
    det = {k: mser5(v) for k, v in series.items()}
    print("LAMMPS MSER-5 per series [s]: " + ", ".join(
        f"{k} {'not reached' if i is None else f'{times[i]:.2f}'}" for k, i in det.items()))
    if any(i is None for i in det.values()):
        sys.exit("LAMMPS: steady state not reached")
    t_l, set_l = max((times[i], k) for k, i in det.items())
    t_l_ke = times[det["kinetic energy"]]
    from_l = math.ceil(t_l / SNAP - 1e-9) * SNAP
    sel = [j for j, t in enumerate(times) if t >= from_l - 1e-9]
    dt_step = times[1] / ts[1][0]
    temp = lambda z: (z[4] - z[1] ** 2 + z[5] - z[2] ** 2 + z[6] - z[3] ** 2) / 3.0
    lu = [mean_se([prof[j][1][k][1] / U for j in sel]) for k in range(NZ)]
    lt = [mean_se([temp(prof[j][1][k]) / tscale for j in sel]) for k in range(NZ)]
    ln = [sum(prof[j][1][k][0] for j in sel) / len(sel) for k in range(NZ)]
    dumps = {s: y for s, y in read_dump_y(f"{ldir}/dump_y.txt").items() if s * dt_step >= from_l - 1e-9}
    vol = Lx * Lz * w
    lphi = [sum(slab(y, d / 2, k * w, (k + 1) * w) for ys in dumps.values() for y in ys)
            / len(dumps) / vol for k in range(NZ)]

    s = tomllib.load(open(summ, "rb"))
    ss, lt_o = s["steady_state"], s["long_term"]
    if not ss["reached"]:
        sys.exit("ours: steady state not reached")
    ou, ot, ophi = lt_o["velocity"], lt_o["temperature"], lt_o["solids_fraction"]
    print(f"ours:   steady state t = {ss['time']:.2f} s (set by {ss['set_by']}), "
          f"averages from {s['average_from']:.2f} s, {s['frames_averaged']} frames, to {s['simulated_time']:.2f} s")
    print(f"LAMMPS: steady state t = {t_l:.2f} s (set by {set_l}; kinetic energy alone {t_l_ke:.2f} s), "
          f"averages from {from_l:.2f} s, {len(sel)} samples, to {times[-1]:.2f} s")
    print()
    print("| zone | y/d | u/U ours | u/U LAMMPS | abs Δu/U | T* ours | T* LAMMPS | ΔT*/T* LAMMPS | ν ours | ν LAMMPS | Δν/ν | N LAMMPS |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
    du, dT, dphi = [], [], []
    for k in range(NZ):
        du.append(abs(ou[k] - lu[k][0]))
        dT.append((ot[k] - lt[k][0]) / lt[k][0])
        dphi.append((ophi[k] - lphi[k]) / lphi[k])
        print(f"| {k + 1} | {cen[k] / d:.1f} | {ou[k]:+.4f} | {lu[k][0]:+.4f} ± {lu[k][1]:.4f} | {du[k]:.4f} "
              f"| {ot[k]:.4f} | {lt[k][0]:.4f} ± {lt[k][1]:.4f} | {100 * dT[k]:+.1f} % "
              f"| {ophi[k]:.4f} | {lphi[k]:.4f} | {100 * dphi[k]:+.1f} % | {ln[k]:.1f} |")
    print()
    print("(± : LAMMPS standard error from 10 consecutive blocks of its averaging window)")
    mu, mT, mp = max(du), max(map(abs, dT)), max(map(abs, dphi))
    print(f"max |Δu/U| = {mu:.4f} (zone {du.index(mu) + 1}) -> target 0.05 {'met' if mu <= 0.05 else 'MISSED'}")
    kT = [abs(v) for v in dT].index(mT)
    print(f"max |ΔT*|/T* = {100 * mT:.1f} % (zone {kT + 1}) -> target 10 % {'met' if mT <= 0.10 else 'MISSED'}")
    print(f"max |Δν|/ν = {100 * mp:.1f} % (zone {[abs(v) for v in dphi].index(mp) + 1})")


if __name__ == "__main__":
    main()
