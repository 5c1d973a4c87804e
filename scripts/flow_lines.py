#!/usr/bin/env python3
"""Plots `packice flow-lines` CSVs: the water's forward velocity u/U (tank frame) along the
hull's side 2, 5, 10 and 20 cm off it, from the recorded CFD flow and the double-body flow,
beside the 1/7-power turbulent flat-plate boundary layer at the same Reynolds number
(delta = 0.37 x Re_x^-0.2, x from the stem; u/U = 1 - (d/delta)^(1/7) inside it), and prints
the line means fore and aft of midship.

    packice flow-lines quick --speed 1.304 --out flow_lines_U1.304.csv
    scripts/flow_lines.py flow_lines_U1.304.csv --speed 1.304 --png docs/figures/flow_lines_U1.304.png
"""

import argparse
import csv
import sys

NU = 1.1386e-6  # packice's 15 deg C water, m^2/s
OFFSETS = [("side_2cm", 0.02), ("side_5cm", 0.05), ("side_10cm", 0.10), ("side_20cm", 0.20)]


def flat_plate_u(x_from_stem, d, speed, nu=NU):
    """The water's forward velocity / U at d off a flat plate x from its leading edge."""
    x = max(x_from_stem, 1e-6)
    delta = 0.37 * x * (speed * x / nu) ** -0.2
    return 1.0 - (d / delta) ** (1.0 / 7.0) if d < delta else 0.0


def read(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def side_table(rows, speed):
    """Per side line and half (fore/aft of midship): (points, CFD, panel, flat-plate) means."""
    side = [r for r in rows if r["line"] == "side_2cm"]
    if not side:
        sys.exit("no side line in the CSV")
    xs = [float(r["x_m"]) for r in side]
    stem, aft_end = max(xs), min(xs)
    mid = 0.5 * (stem + aft_end)
    table = []
    for line, d in OFFSETS:
        for half in ("fore", "aft"):
            pts = [r for r in rows if r["line"] == line and r["recorded_u_mps"]
                   and (float(r["x_m"]) > mid) == (half == "fore")]
            if not pts:
                continue
            n = len(pts)
            cfd = sum(float(r["recorded_u_mps"]) for r in pts) / n / speed
            panel = sum(float(r["panel_u_mps"]) for r in pts) / n / speed
            plate = sum(flat_plate_u(stem - float(r["x_m"]), d, speed) for r in pts) / n
            table.append((line, half, n, cfd, panel, plate))
    return stem, table


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--speed", type=float, required=True, help="ship speed, m/s")
    ap.add_argument("--png", help="write the figure here")
    args = ap.parse_args(argv)
    rows = read(args.csv)
    stem, table = side_table(rows, args.speed)
    print(f"{'line':<10} {'half':<5} {'points':>6} {'CFD u/U':>8} {'panel u/U':>9} {'flat plate u/U':>14}")
    for line, half, n, cfd, panel, plate in table:
        print(f"{line:<10} {half:<5} {n:>6} {cfd:>8.3f} {panel:>9.3f} {plate:>14.3f}")
    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(len(OFFSETS), 1, figsize=(7, 8), sharex=True)
        for ax, (line, d) in zip(axes, OFFSETS):
            pts = sorted((r for r in rows if r["line"] == line), key=lambda r: float(r["x_m"]))
            x = [float(r["x_m"]) for r in pts]
            ax.plot(x, [float(r["panel_u_mps"]) / args.speed for r in pts], label="double body")
            ax.plot([float(r["x_m"]) for r in pts if r["recorded_u_mps"]],
                    [float(r["recorded_u_mps"]) / args.speed for r in pts if r["recorded_u_mps"]],
                    label="coarse CFD (recorded)")
            ax.plot(x, [flat_plate_u(stem - xi, d, args.speed) for xi in x], "--",
                    label="flat-plate boundary layer")
            ax.set_ylabel("u/U")
            ax.set_title(f"{int(round(d * 100))} cm off the hull's side", fontsize=9)
            ax.grid(alpha=0.3)
        axes[0].legend(fontsize=8)
        axes[-1].set_xlabel("x from the AP (m); the stem at %.2f m" % stem)
        fig.suptitle(f"The water beside the hull at {args.speed} m/s, at the floes' depth")
        fig.tight_layout()
        fig.savefig(args.png, dpi=110)
        print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
