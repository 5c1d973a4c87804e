#!/usr/bin/env python3
"""How much of a recorded flow wakes the floes: per recording (packice's `flow_U*.json` or
`.json.gz`), the share of its sampled nodes where the water moves faster than
the wake rule's 1 % of the ship's speed (`fluid::WAKE_FRACTION_OF_SHIP_SPEED`), and the median
speed over U (|v|, all three components, as the rule takes it), in bands of distance |y| from
the centreline. A sleeping floe wakes where the water at its centre moves faster than that.

Whether that water is the ship's waves: in a steady wave pattern seen from the ship, the
linearised free-surface condition U u' = g eta ties the water's forward velocity to the
surface's height, u' = g eta / U (decaying below the surface as exp(k z), k = g / U^2). Per
band the script prints the correlation of u with eta (from the calm level) and the median of
|u| over g |eta| / U: near 1 and a correlation near 1 is wave motion, not noise.

    scripts/recording_wake.py assets/flows/coarse/flow_U1.304.json \
        assets/flows/refined/flow_U1.304.json.gz
"""

import argparse
import gzip
import json
import math

WAKE_FRACTION = 0.01
G = 9.81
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
    waves = {b: [] for b in BANDS}
    speeds = []
    for k, v in enumerate(rec["velocity"]):
        if v is None:
            continue
        s = math.sqrt(v[0] ** 2 + v[1] ** 2 + v[2] ** 2) / u
        speeds.append(s)
        y = abs(y0 + step * (k // nx))
        eta = rec["surface_z"][k]
        for lo, hi in BANDS:
            if lo <= y < hi:
                bands[(lo, hi)].append(s)
                if eta is not None:
                    waves[(lo, hi)].append((v[0], eta))

    def summary(values):
        if not values:
            return None
        values = sorted(values)
        return {"nodes": len(values),
                "moving_share": sum(1 for s in values if s > WAKE_FRACTION) / len(values),
                "median_over_u": values[len(values) // 2]}

    def wave_check(pairs):
        if len(pairs) < 3:
            return None
        us = [p[0] for p in pairs]
        etas = [p[1] for p in pairs]
        ratios = sorted(abs(a) / (G * abs(e) / u) for a, e in zip(us, etas) if e != 0.0)
        return {"u_eta_correlation": correlation(us, etas),
                "median_u_over_g_eta_by_u": ratios[len(ratios) // 2] if ratios else None}

    out = {"speed_mps": u, "all": summary(speeds),
           "bands": {f"{lo}-{hi}": summary(v) for (lo, hi), v in bands.items()}}
    for (lo, hi), pairs in waves.items():
        if out["bands"][f"{lo}-{hi}"]:
            out["bands"][f"{lo}-{hi}"]["waves"] = wave_check(pairs)
    return out


def correlation(a, b):
    """Pearson's correlation of two equal-length lists (None where either is constant)."""
    n = len(a)
    ma, mb = sum(a) / n, sum(b) / n
    sab = sum((x - ma) * (y - mb) for x, y in zip(a, b))
    saa = sum((x - ma) ** 2 for x in a)
    sbb = sum((y - mb) ** 2 for y in b)
    return sab / math.sqrt(saa * sbb) if saa > 0 and sbb > 0 else None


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
                w = s.get("waves")
                wave = ""
                if w and w["u_eta_correlation"] is not None:
                    wave = (f"; u against g eta / U: correlation {w['u_eta_correlation']:.2f}, "
                            f"median ratio {w['median_u_over_g_eta_by_u']:.2f}")
                print(f"  |y| {band} m: {s['nodes']} nodes, {100 * s['moving_share']:.0f} % "
                      f"moving, median |v|/U {s['median_over_u']:.4f}{wave}")


if __name__ == "__main__":
    main()
