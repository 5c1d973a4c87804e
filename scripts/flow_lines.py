#!/usr/bin/env python3
"""Plots `packice flow-lines` CSVs (one per CFD level): the water's forward velocity u/U
(tank frame) along the hull's side 2, 5, 10 and 20 cm off it, from the recorded CFD flow and
the double-body flow, beside the 1/7-power turbulent flat-plate boundary layer at the same
Reynolds number (delta = 0.37 x Re_x^-0.2, x from the stem; u/U = 1 - (d/delta)^(1/7) inside
it); prints the line means fore and aft of midship and, per half, the boundary layer's
displacement thickness: the integral over the distance d off the hull of the water's forward
velocity in excess of the double body's, (u_CFD - u_panel)/U, from the wall (where the water
moves with the hull: 1) out through the four lines to 20 cm, by the trapezoid rule; the flat
plate's by the same rule on the same points, and exactly (delta/8).

    packice flow-lines quick --speed 1.304 --out flow_lines_U1.304.csv
    scripts/flow_lines.py flow_lines_U1.304.csv --speed 1.304 --png docs/figures/flow_lines_U1.304.png
    scripts/flow_lines.py coarse.csv refined.csv --label coarse,refined --speed 1.304
"""

import argparse
import csv
import pathlib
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


def trapezoid(xs, ys):
    return sum(0.5 * (ys[k] + ys[k + 1]) * (xs[k + 1] - xs[k]) for k in range(len(xs) - 1))


def displacement_thickness(table, stem, mid, speed):
    """Per half (fore, aft): the CFD's displacement thickness over the double body's flow
    and the flat plate's on the same points, and the flat plate's exact delta/8 at the
    half's middle, m. From the side means of `side_table`."""
    ds = [0.0] + [d for _, d in OFFSETS]
    out = []
    for half in ("fore", "aft"):
        rows = {line: (cfd, panel, plate) for line, h, _, cfd, panel, plate in table if h == half}
        if len(rows) != len(OFFSETS):
            continue
        excess = [1.0] + [rows[line][0] - rows[line][1] for line, _ in OFFSETS]
        plate = [1.0] + [rows[line][2] for line, _ in OFFSETS]
        x_from_stem = (stem - mid) * (0.5 if half == "fore" else 1.5)
        delta = 0.37 * x_from_stem * (speed * x_from_stem / NU) ** -0.2
        out.append((half, trapezoid(ds, excess), trapezoid(ds, plate), delta / 8.0))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+", help="flow-lines CSVs, one per CFD level")
    ap.add_argument("--label", help="their names, comma-separated [the files' stems]")
    ap.add_argument("--speed", type=float, required=True, help="ship speed, m/s")
    ap.add_argument("--png", help="write the figure here")
    args = ap.parse_args(argv)
    labels = args.label.split(",") if args.label else [pathlib.Path(c).stem for c in args.csv]
    if len(labels) != len(args.csv):
        sys.exit(f"--label names {len(labels)} levels, {len(args.csv)} CSVs given")
    runs = []
    for path, label in zip(args.csv, labels):
        rows = read(path)
        stem, table = side_table(rows, args.speed)
        xs = [float(r["x_m"]) for r in rows if r["line"] == "side_2cm"]
        mid = 0.5 * (stem + min(xs))
        runs.append((label, rows, stem, table, mid))
        print(f"{label}:")
        print(f"{'line':<10} {'half':<5} {'points':>6} {'CFD u/U':>8} {'panel u/U':>9} {'flat plate u/U':>14}")
        for line, half, n, cfd, panel, plate in table:
            print(f"{line:<10} {half:<5} {n:>6} {cfd:>8.3f} {panel:>9.3f} {plate:>14.3f}")
        print(f"{'half':<5} {'CFD delta* (mm)':>15} {'flat plate, same points (mm)':>28} "
              f"{'flat plate delta/8 (mm)':>23}")
        for half, cfd, plate, exact in displacement_thickness(table, stem, mid, args.speed):
            print(f"{half:<5} {1e3 * cfd:>15.1f} {1e3 * plate:>28.1f} {1e3 * exact:>23.1f}")
    if args.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(len(OFFSETS), 1, figsize=(7, 8), sharex=True)
        _, rows0, stem, _, _ = runs[0]
        for ax, (line, d) in zip(axes, OFFSETS):
            pts = sorted((r for r in rows0 if r["line"] == line), key=lambda r: float(r["x_m"]))
            x = [float(r["x_m"]) for r in pts]
            ax.plot(x, [float(r["panel_u_mps"]) / args.speed for r in pts], label="double body")
            for label, rows, _, _, _ in runs:
                pts = sorted((r for r in rows if r["line"] == line and r["recorded_u_mps"]),
                             key=lambda r: float(r["x_m"]))
                ax.plot([float(r["x_m"]) for r in pts],
                        [float(r["recorded_u_mps"]) / args.speed for r in pts],
                        label=f"{label} CFD (recorded)")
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
