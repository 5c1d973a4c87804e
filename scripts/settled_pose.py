#!/usr/bin/env python3
"""The sinkage and trim a coupled run settles to, from its time series (packice's
`timeseries_U*.csv`): after the ramp the ship's heave and pitch swing about their settled
values, lightly damped. Each is fitted, from the moment it is released, with a damped
oscillation about a constant,

    x(t) = c + exp(-lam s) (a cos(w s) + b sin(w s)),   s = t - t_free,

by least squares (c, a, b linear; w and lam on a grid, then refined), and c is the settled
value: what `[ship] start_heave_m` and `start_pitch_rad` take to sail there from the start
(docs/coupled.md, "The start's heave transient"). Also printed: the period, the damping ratio,
the residual, and the mean over the last whole period (a cruder estimate, for comparison).

    scripts/settled_pose.py /tmp/packice-record/coarse/out_U1.304/timeseries_U1.304.csv
"""

import argparse
import csv
import math

import numpy as np


def fit_damped(t, x):
    """Least-squares damped oscillation about a constant: a dict with c, period_s, zeta, rms."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    s = t - t[0]
    span = s[-1]

    def solve(w, lam):
        e = np.exp(-lam * s)
        basis = np.column_stack([np.ones_like(s), e * np.cos(w * s), e * np.sin(w * s)])
        coef, *_ = np.linalg.lstsq(basis, x, rcond=None)
        r = x - basis @ coef
        return float(r @ r), coef

    best = None
    # Periods from a tenth of the record to twice it; decay rates up to 10 per period.
    for period in np.geomspace(span / 10, 2 * span, 120):
        w = 2 * math.pi / period
        for lam in np.linspace(0.0, 10.0 / period, 60):
            sse, coef = solve(w, lam)
            if best is None or sse < best[0]:
                best = (sse, w, lam, coef)
    _, w, lam, _ = best
    # Refine about the grid's best by shrinking steps.
    dw, dl = 0.05 * w, 0.05 * max(lam, 0.1)
    for _ in range(60):
        improved = False
        for cw, cl in ((w + dw, lam), (w - dw, lam), (w, lam + dl), (w, max(0.0, lam - dl))):
            sse, coef = solve(cw, cl)
            if sse < best[0]:
                best = (sse, cw, cl, coef)
                w, lam = cw, cl
                improved = True
        if not improved:
            dw, dl = dw / 2, dl / 2
    sse, w, lam, coef = best
    return {
        "c": float(coef[0]),
        "period_s": 2 * math.pi / w,
        "zeta": lam / math.hypot(lam, w),
        "rms": math.sqrt(sse / len(x)),
    }


def last_period_mean(t, x, period):
    """The mean of x over its last whole period (all of it if shorter)."""
    t = np.asarray(t, float)
    x = np.asarray(x, float)
    keep = t >= t[-1] - period
    return float(x[keep].mean())


def released(t, x):
    """From the last row at which x is still exactly its starting value (the end of the hold)."""
    moving = [i for i, v in enumerate(x) if v != x[0]]
    if not moving:
        return t[:0], x[:0]
    first = max(0, moving[0] - 1)
    return t[first:], x[first:]


def settled(path):
    """Per quantity (heave_m, pitch_rad): its fit and last-period mean, from the csv."""
    with open(path) as f:
        rows = list(csv.DictReader(f))
    t = [float(r["t_s"]) for r in rows]
    out = {}
    for name in ("heave_m", "pitch_rad"):
        x = [float(r[name]) for r in rows]
        tf, xf = released(t, x)
        if len(tf) < 10:
            raise SystemExit(f"error: {path}: {name} is held for all but {len(tf)} rows: not free?")
        fit = fit_damped(tf, xf)
        fit["last_period_mean"] = last_period_mean(tf, xf, fit["period_s"])
        fit["free_from_s"] = tf[0]
        out[name] = fit
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("timeseries", nargs="+", help="timeseries_U*.csv of coupled runs")
    args = ap.parse_args()
    for path in args.timeseries:
        print(path)
        pose = settled(path)
        for name, f in pose.items():
            scale, unit = (1e3, "mm") if name == "heave_m" else (1e3, "mrad")
            print(
                f"  {name}: settled {scale * f['c']:+.2f} {unit} (last period's mean "
                f"{scale * f['last_period_mean']:+.2f}), period {f['period_s']:.2f} s, "
                f"damping ratio {f['zeta']:.3f}, residual {scale * f['rms']:.2f} {unit}, "
                f"free from {f['free_from_s']:.2f} s"
            )
        print(
            f"  --set ship.start_heave_m={pose['heave_m']['c']:.5f} "
            f"--set ship.start_pitch_rad={pose['pitch_rad']['c']:.5f}"
        )


if __name__ == "__main__":
    main()
