#!/usr/bin/env python3
"""Compare two --record files of mock_packice.py (e.g. a serial and a parallel run).

    compare_records.py A.jsonl B.jsonl [--force-digits 3] [--sample-digits 3]

Each step's forces and moments (pressure and viscous, each vector) must agree to
--force-digits significant figures (|a - b| <= 0.5 * 10^(1 - digits) * |a|, per vector);
velocity and surface_z must have the same NaN pattern and agree to --sample-digits
significant figures of the step's largest value (|a - b| <= 0.5 * 10^(1 - digits) * max|a|). Prints the worst differences; exit status 0 when all agree.
"""

import argparse
import json
import sys

import numpy as np


def load(path):
    steps = []
    with open(path) as f:
        for line in f:
            r = json.loads(line)
            if r.get("type") == "step":
                steps.append(r)
    return steps


def arr(x):
    return np.array([np.nan if v is None else v for v in np.ravel(np.array(x, dtype=object))], dtype=float)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--force-digits", type=int, default=3)
    ap.add_argument("--sample-digits", type=int, default=3)
    o = ap.parse_args()
    A, B = load(o.a), load(o.b)
    ok = True
    if len(A) != len(B) or not A:
        print(f"compare: {len(A)} and {len(B)} steps")
        return 1
    rel = 0.5 * 10.0 ** (1 - o.force_digits)
    worst = {}
    for a, b in zip(A, B):
        if a["index"] != b["index"] or abs(a["time"] - b["time"]) > 1e-12:
            print(f"compare: step {a['index']} t {a['time']} vs step {b['index']} t {b['time']}")
            ok = False
        for k in ("force_pressure", "force_viscous", "moment_pressure", "moment_viscous"):
            fa, fb = np.array(a[k]), np.array(b[k])
            d = np.linalg.norm(fa - fb) / max(np.linalg.norm(fa), 1e-300)
            worst[k] = max(worst.get(k, 0.0), d)
            if d > rel:
                print(f"compare: step {a['index']} {k}: {fa} vs {fb} (relative {d:.2g})")
                ok = False
        for k in ("velocity", "surface_z"):
            va, vb = arr(a[k]), arr(b[k])
            if va.shape != vb.shape or not np.array_equal(np.isnan(va), np.isnan(vb)):
                print(f"compare: step {a['index']} {k}: NaN patterns or shapes differ")
                ok = False
                continue
            m = ~np.isnan(va)
            scale = float(np.max(np.abs(va[m]))) if m.any() else 1.0
            d = float(np.max(np.abs(va[m] - vb[m]))) / max(scale, 1e-300) if m.any() else 0.0
            worst[k] = max(worst.get(k, 0.0), d)
            if d > 0.5 * 10.0 ** (1 - o.sample_digits):
                print(f"compare: step {a['index']} {k}: differ by {d:.3g}")
                ok = False
    print("compare: %d steps; worst relative force/moment differences: %s; worst relative sample differences: %s"
          % (len(A),
             ", ".join(f"{k} {worst[k]:.2g}" for k in ("force_pressure", "force_viscous", "moment_pressure", "moment_viscous")),
             ", ".join(f"{k} {worst[k]:.2g}" for k in ("velocity", "surface_z"))))
    print("compare: OK" if ok else "compare: FAILED")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
