#!/usr/bin/env python3
"""Generate tests/data/dwt_db3_reference.txt with PyWavelets.

Usage (from the crate root):
    pip install PyWavelets numpy
    python3 tests/data/make_dwt_reference.py > tests/data/dwt_db3_reference.txt

The reference is the MATLAB-equivalent multi-level DWT used by the analysis
library (SPEC section 6): `wavedec(x, 5, 'db3')` with MATLAB's default
half-point symmetric extension, which is PyWavelets `mode='symmetric'`.
A_j and D_j are the full-length reconstructions of MATLAB
`wrcoef('a'|'d', C, L, 'db3', j)`, obtained here by `waverec` with every
other coefficient array set to zero.  A second block checks the
`mode='periodization'` transform of the first 128 samples (level 4).

File format: blocks of
    <name> <count>
    <value>            (count lines, repr of a float64)
"""
import math

import numpy as np
import pywt

N = 200
LEVEL = 5
WAVELET = "db3"


def test_signal(n):
    """Deterministic signal: two sines, a fast cosine and a ramp."""
    t = np.arange(n, dtype=np.float64)
    return (
        np.sin(2.0 * math.pi * t / 37.0)
        + 0.5 * np.sin(2.0 * math.pi * t / 9.3 + 0.4)
        + 0.2 * np.cos(2.0 * math.pi * t / 4.1)
        + 0.01 * t
    )


def emit(name, values):
    values = np.asarray(values, dtype=np.float64)
    print(f"{name} {values.size}")
    for v in values:
        print(repr(float(v)))


def full_length_reconstructions(coeffs, wavelet, mode, n):
    """wrcoef-equivalent A_j and D_j, j = 1..level, via zeroed waverec."""
    level = len(coeffs) - 1
    zeros = [np.zeros_like(c) for c in coeffs]
    approximations, details = {}, {}
    for j in range(1, level + 1):
        # coeffs = [cA_L, cD_L, ..., cD_1]; cD_j sits at index level - j + 1.
        a = list(zeros)
        a[0] = coeffs[0]
        for k in range(j + 1, level + 1):
            a[level - k + 1] = coeffs[level - k + 1]
        approximations[j] = pywt.waverec(a, wavelet, mode=mode)[:n]
        d = list(zeros)
        d[level - j + 1] = coeffs[level - j + 1]
        details[j] = pywt.waverec(d, wavelet, mode=mode)[:n]
    return approximations, details


def main():
    x = test_signal(N)
    emit("signal", x)
    coeffs = pywt.wavedec(x, WAVELET, mode="symmetric", level=LEVEL)
    emit(f"cA{LEVEL}", coeffs[0])
    for i, c in enumerate(coeffs[1:]):
        emit(f"cD{LEVEL - i}", c)
    approximations, details = full_length_reconstructions(coeffs, WAVELET, "symmetric", N)
    for j in range(1, LEVEL + 1):
        emit(f"A{j}", approximations[j])
    for j in range(1, LEVEL + 1):
        emit(f"D{j}", details[j])

    xp = x[:128]
    per = pywt.wavedec(xp, WAVELET, mode="periodization", level=4)
    emit("per_signal", xp)
    emit("per_cA4", per[0])
    for i, c in enumerate(per[1:]):
        emit(f"per_cD{4 - i}", c)


if __name__ == "__main__":
    main()
