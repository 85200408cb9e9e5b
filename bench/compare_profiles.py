#!/usr/bin/env python3
"""Compares y-zone profiles of granular bench and LAMMPS (fix ave/chunk files).

Each file holds blocks (one per output interval) of per-zone averages:
Chunk Coord1 Ncount vx vy vz vx^2 vy^2 vz^2. Per block and zone:
u = <vx>, T = (<v.v> - <v>.<v>) / 3 (deviation from the block's zone mean).
Means over blocks, standard errors from the block-to-block spread.
Usage: compare_profiles.py ENGINE_FILE LAMMPS_FILE U d shear_rate
"""
import math
import sys


def blocks(path):
    out, cur, need = [], [], 0
    for line in open(path):
        if line.startswith("#") or not line.strip():
            continue
        f = line.split()
        if need == 0:
            need = int(f[1])
            cur = []
            continue
        cur.append([float(x) for x in f[1:]])
        need -= 1
        if need == 0:
            out.append(cur)
    return out


def stats(bl, U, d, g):
    nz = len(bl[0])
    res = []
    for k in range(nz):
        us, ts, ys = [], [], bl[0][k][0]
        for b in bl:
            y, n, vx, vy, vz, sx, sy, sz = b[k]
            if n <= 0:
                continue
            us.append(vx / U)
            t = (sx - vx * vx + sy - vy * vy + sz - vz * vz) / 3.0
            ts.append(t / (d * d * g * g))
        res.append((ys / d, mean_se(us), mean_se(ts)))
    return res


def mean_se(x):
    n = len(x)
    m = sum(x) / n
    if n < 2:
        return m, float("nan")
    var = sum((v - m) ** 2 for v in x) / (n - 1)
    return m, math.sqrt(var / n)


def main():
    ef, lf, U, d, g = sys.argv[1], sys.argv[2], *map(float, sys.argv[3:6])
    e, l = stats(blocks(ef), U, d, g), stats(blocks(lf), U, d, g)
    nb = (len(blocks(ef)), len(blocks(lf)))
    print(f"blocks: engine {nb[0]}, LAMMPS {nb[1]}; errors are 1 standard error of the block means")
    print()
    print("| zone | y/d | u_x/U engine | u_x/U LAMMPS | z | T/(d² γ̇²) engine | T/(d² γ̇²) LAMMPS | z |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    zs_u, zs_t = [], []
    for k, (a, b) in enumerate(zip(e, l)):
        (ua, sua), (ta, sta) = a[1], a[2]
        (ub, sub), (tb, stb) = b[1], b[2]
        zu = (ua - ub) / math.hypot(sua, sub)
        zt = (ta - tb) / math.hypot(sta, stb)
        zs_u.append(zu)
        zs_t.append(zt)
        print(
            f"| {k + 1} | {a[0]:.2f} | {ua:+.4f} ± {sua:.4f} | {ub:+.4f} ± {sub:.4f} | {zu:+.1f} "
            f"| {ta:.4f} ± {sta:.4f} | {tb:.4f} ± {stb:.4f} | {zt:+.1f} |"
        )
    chi_u = sum(z * z for z in zs_u)
    chi_t = sum(z * z for z in zs_t)
    n = len(zs_u)
    print()
    print(
        f"u_x: chi^2 = {chi_u:.1f} over {n} zones, max |z| = {max(map(abs, zs_u)):.2f}; "
        f"T: chi^2 = {chi_t:.1f} over {n} zones, max |z| = {max(map(abs, zs_t)):.2f}"
    )


if __name__ == "__main__":
    main()
