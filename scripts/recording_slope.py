#!/usr/bin/env python3
"""The free-surface slope a recording gives the floes along `packice flow-lines` lines, two
ways: as packice took it before the nodal slope (central differences of heights interpolated
half a grid step either side, each interpolated over the corners in water with renormalised
weights), and from one-sided differences at the nodes (central where both neighbours are in
water), interpolated the same way, as `SampledField::surface_slope` now takes it. Next to the hull, where a cell has
corners without water, the first flattens the slope; the second keeps a planar surface's
slope exactly. Prints the mean |slope| per line, and fore of x = 3.5 m.

    packice flow-lines quick --speed 1.304 --recording assets/flows/refined-held --out lines.csv
    scripts/recording_slope.py assets/flows/refined-held/flow_U1.304.json.gz lines.csv
"""

import argparse
import csv
import gzip
import json
import math


class Recording:
    def __init__(self, path):
        opener = gzip.open if path.endswith(".gz") else open
        with opener(path, "rt") as f:
            r = json.load(f)
        g = r["grid"]
        self.nx, self.ny, self.h = g["nx"], g["ny"], g["step"]
        self.x0, self.y0 = g["x0"], g["y0"]
        self.mirrored = r["mirrored"]
        self.z = [
            z if v is not None and z is not None else None
            for v, z in zip(r["velocity"], r["surface_z"])
        ]

    def corners(self, x, y):
        u, v = (x - self.x0) / self.h, (y - self.y0) / self.h
        if u < 0 or v < 0 or u >= self.nx - 1 or v >= self.ny - 1:
            return []
        i, j = int(u), int(v)
        fu, fv = u - i, v - j
        k = j * self.nx + i
        return [(k, (1 - fu) * (1 - fv)), (k + 1, fu * (1 - fv)),
                (k + self.nx, (1 - fu) * fv), (k + self.nx + 1, fu * fv)]

    def interpolate(self, values, x, y):
        """Over the corners that hold a value, renormalised (packice's rule)."""
        total, weight = None, 0.0
        for k, w in self.corners(x, y):
            if values[k] is not None:
                total = values[k] * w if total is None else total + values[k] * w
                weight += w
        return None if weight <= 0 else total * (1 / weight)

    def height(self, x, y):
        return self.interpolate(self.z, x, abs(y) if self.mirrored else y)

    def slope_before(self, x, y):
        d = 0.5 * self.h

        def diff(a, b):
            return (b - a) / (2 * d) if a is not None and b is not None else 0.0

        return (diff(self.height(x - d, y), self.height(x + d, y)),
                diff(self.height(x, y - d), self.height(x, y + d)))

    def node_value(self, i, j):
        if not (0 <= i < self.nx and 0 <= j < self.ny):
            return None
        y = self.y0 + j * self.h
        if self.mirrored and y < -1e-9:
            j = round((-y - self.y0) / self.h)
            if not 0 <= j < self.ny:
                return None
        return self.z[j * self.nx + i]

    def node_slope(self, k):
        i, j = k % self.nx, k // self.nx
        c = self.z[k]

        def one(a, b):
            if a is not None and b is not None:
                return (b - a) / (2 * self.h)
            if b is not None:
                return (b - c) / self.h
            if a is not None:
                return (c - a) / self.h
            return 0.0

        return (one(self.node_value(i - 1, j), self.node_value(i + 1, j)),
                one(self.node_value(i, j - 1), self.node_value(i, j + 1)))

    def slope_nodal(self, x, y):
        flip = self.mirrored and y < 0
        y = abs(y) if self.mirrored else y
        sx = sy = weight = 0.0
        for k, w in self.corners(x, y):
            if self.z[k] is not None:
                gx, gy = self.node_slope(k)
                sx, sy, weight = sx + gx * w, sy + gy * w, weight + w
        if weight <= 0:
            return (0.0, 0.0)
        return (sx / weight, (-sy if flip else sy) / weight)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("recording")
    ap.add_argument("lines", help="a `packice flow-lines` CSV")
    a = ap.parse_args()
    rec = Recording(a.recording)
    rows = list(csv.DictReader(open(a.lines)))
    print(f"{'line':<10} {'points':>6} {'before':>8} {'nodal':>8} {'fore before':>11} {'fore nodal':>11}")
    for line in dict.fromkeys(r["line"] for r in rows):
        pts = [(float(r["x_m"]), float(r["y_m"])) for r in rows if r["line"] == line]
        before = [math.hypot(*rec.slope_before(x, y)) for x, y in pts]
        nodal = [math.hypot(*rec.slope_nodal(x, y)) for x, y in pts]
        fore = [(p, q) for (x, _), p, q in zip(pts, before, nodal) if x > 3.5]
        mean = lambda v: sum(v) / len(v) if v else float("nan")  # noqa: E731
        print(f"{line:<10} {len(pts):>6} {mean(before):>8.4f} {mean(nodal):>8.4f} "
              f"{mean([p for p, _ in fore]):>11.4f} {mean([q for _, q in fore]):>11.4f}")


if __name__ == "__main__":
    main()
