#!/usr/bin/env python3
"""How much of a recorded flow wakes the floes: per recording (packice's `flow_U*.json` or
`.json.gz`), the share of its sampled nodes where the water moves faster than
the wake rule's 1 % of the ship's speed (`fluid::WAKE_FRACTION_OF_SHIP_SPEED`), and the median
speed over U (|v|, all three components, as the rule takes it), in bands of distance |y| from the centreline. A sleeping floe wakes
where the water at its centre moves faster than that.

    scripts/recording_wake.py assets/flows/coarse/flow_U1.304.json \
        assets/flows/refined/flow_U1.304.json.gz
"""

import argparse
import gzip
import json
import math

WAKE_FRACTION = 0.01
BANDS = [(0.0, 0.5), (0.5, 1.0), (1.0, 1.5), (1.5, 2.5)]


def load(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return json.load(f)


def wake_report(rec):
    """The numbers this script prints, for one recording (a dict)."""
    g = rec["grid"]
    nx, step, y0 = g["nx"], g["step"], g["y0"]
    u = rec["speed_mps"]
    bands = {b: [] for b in BANDS}
    speeds = []
    for k, v in enumerate(rec["velocity"]):
        if v is None:
            continue
        s = math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2) / u
        speeds.append(s)
        y = abs(y0 + step * (k // nx))
        for lo, hi in BANDS:
            if lo <= y < hi:
                bands[(lo, hi)].append(s)

    def summary(values):
        if not values:
            return None
        values = sorted(values)
        return {"nodes": len(values),
                "moving_share": sum(1 for s in values if s > WAKE_FRACTION) / len(values),
                "median_over_u": values[len(values) // 2]}

    return {"speed_mps": u, "all": summary(speeds),
            "bands": {f"{lo}-{hi}": summary(v) for (lo, hi), v in bands.items()}}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("recordings", nargs="+")
    args = p.parse_args()
    for path in args.recordings:
        r = wake_report(load(path))
        a = r["all"]
        print(f"{path}: U = {r['speed_mps']} m/s, {a['nodes']} nodes, "
              f"{100 * a['moving_share']:.0f} % faster than 1 % of U, median |v|/U "
              f"{a['median_over_u']:.4f}")
        for band, s in r["bands"].items():
            if s:
                print(f"  |y| {band} m: {s['nodes']} nodes, {100 * s['moving_share']:.0f} % "
                      f"moving, median |v|/U {s['median_over_u']:.4f}")


if __name__ == "__main__":
    main()
