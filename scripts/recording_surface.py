#!/usr/bin/env python3
"""The free surface a recorded flow gives the floes, about the bow: per recording (packice's
`flow_U*.json` or `.json.gz`), the nodes with a surface height, those whose height sits at an
end of the CFD's surface probes (a bound, not a height: `coupling/PROTOCOL.md`), and the
surface's slope |grad eta| (central differences between nodes that all hold a height) over
the bow's region, x from 1.7 m aft of the hull's forward end to 0.3 m ahead of it and
|y| < 0.9 m, by distance from the nearest node without a sample (the hull's side): its mean,
90th percentile and largest value. The floes feel -g grad eta (docs/dem.md).

    scripts/recording_surface.py assets/flows/coarse/flow_U1.304.json \
        assets/flows/refined/flow_U1.304.json.gz
"""

import argparse
import gzip
import json
import math
import sys

RINGS = [(0.0, 0.12), (0.12, 0.25), (0.25, 0.5), (0.5, 2.0)]


def load(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return json.load(f)


def surface_report(rec, probe_range=0.1):
    """The numbers this script prints, for one recording (a dict)."""
    g = rec["grid"]
    nx, ny, step = g["nx"], g["ny"], g["step"]
    z = rec["surface_z"]
    xs = [g["x0"] + step * i for i in range(nx)]
    ys = [g["y0"] + step * j for j in range(ny)]

    def at(i, j):
        if 0 <= i < nx and 0 <= j < ny:
            return z[j * nx + i]
        return None

    held = [k for k, v in enumerate(z) if v is not None]
    bounds = [k for k in held if abs(z[k]) >= probe_range * (1 - 1e-9)]
    missing = [(xs[k % nx], ys[k // nx]) for k, v in enumerate(z) if v is None]
    front = rec["hull"]["length_m"]
    rings = {r: [] for r in RINGS}
    largest = (0.0, None)
    for j in range(ny):
        for i in range(nx):
            x, y = xs[i], ys[j]
            if not (front - 1.7 <= x <= front + 0.3 and abs(y) < 0.9):
                continue
            c = [at(i - 1, j), at(i + 1, j), at(i, j - 1), at(i, j + 1), at(i, j)]
            if any(v is None for v in c):
                continue
            slope = math.hypot((c[1] - c[0]) / (2 * step), (c[3] - c[2]) / (2 * step))
            d = min((math.hypot(x - mx, y - my) for mx, my in missing), default=math.inf)
            for lo, hi in RINGS:
                if lo < d <= hi:
                    rings[(lo, hi)].append(slope)
            if slope > largest[0]:
                largest = (slope, (x, y, d))
    return {
        "step_m": step,
        "nodes_with_surface": len(held),
        "nodes_at_probe_bound": len(bounds),
        "rings": {
            f"{lo:.2f}-{hi:.2f}": _stats(v) for (lo, hi), v in rings.items() if v
        },
        "largest_slope": largest[0],
        "largest_at": largest[1],
    }


def _stats(values):
    v = sorted(values)
    p90 = v[min(len(v) - 1, int(math.ceil(0.9 * len(v))) - 1)]
    return {"n": len(v), "mean": sum(v) / len(v), "p90": p90, "max": v[-1]}


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("recordings", nargs="+")
    p.add_argument("--probe-range", type=float, default=0.1,
                   help="the coupled run's flow.surface_range_m (default 0.1 m)")
    a = p.parse_args(argv)
    for path in a.recordings:
        try:
            r = surface_report(load(path), a.probe_range)
        except (OSError, ValueError, KeyError) as e:
            sys.exit(f"{path}: {e}")
        print(f"{path}: grid {r['step_m']} m, {r['nodes_with_surface']} nodes with a surface, "
              f"{r['nodes_at_probe_bound']} at a probe bound (|eta| = {a.probe_range} m)")
        print("  slope about the bow, by distance from the nearest node without a sample:")
        for ring, s in r["rings"].items():
            print(f"    {ring} m: {s['n']:4d} nodes, mean {s['mean']:.3f}, "
                  f"p90 {s['p90']:.3f}, max {s['max']:.3f}")
        if r["largest_at"]:
            x, y, d = r["largest_at"]
            print(f"  largest {r['largest_slope']:.3f} at x = {x:.2f} m, y = {y:.2f} m, "
                  f"{d:.2f} m from the nearest node without a sample")


if __name__ == "__main__":
    main()
