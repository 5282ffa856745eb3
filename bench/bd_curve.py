"""BD-rate of two rate-distortion curves, for the by-hand benchmarks (option_bd_rate.py, perf15/build_bd_rate.py).

A curve is a sorted list of (PSNR, log(bytes), ...) points. bd(a, c) is the mean difference of
log(bytes) of c against a over the PSNR range both cover (piecewise-linear, 50 intervals,
trapezoid rule), as a percentage; nan when the ranges do not overlap.
"""
import math


def interp(c, x):
    for (x0, y0, *_), (x1, y1, *_) in zip(c, c[1:]):
        if x0 <= x <= x1: return y0 + (y1 - y0) * (x - x0) / (x1 - x0) if x1 > x0 else y0
    return None


def bd(a, c):
    lo, hi = max(a[0][0], c[0][0]), min(a[-1][0], c[-1][0])
    if hi <= lo: return float('nan')
    n = 50; s = 0
    for i in range(n + 1):
        x = lo + (hi - lo) * i / n; s += (interp(c, x) - interp(a, x)) * (0.5 if i in (0, n) else 1)
    return 100 * (math.exp(s / n) - 1)
