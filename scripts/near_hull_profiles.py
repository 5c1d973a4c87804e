#!/usr/bin/env python3
"""Vertical profiles of a coupled run's CFD water beside the hull, from the solver's own cells
(not packice's samples): the forward velocity u/U (tank frame), the water fraction and the
turbulence model's eddy viscosity nut, against depth, at a few stations along the hull, 2 and
9 cm off its widest waterline. It tells whether water that moves with the hull is a boundary
layer (the same at every depth down the side) or something tied to the free surface.

CASE is a foam_case copy that ran decomposed (processor*/TIME with U, alpha.water, nut,
cellTypes); the hull's travel at TIME maps the CFD frame (origin at the AP of the ship at
rest) to the ship's: it is read from packice's time series in OUT (bow_x_m at TIME less at
t = 0). OpenFOAM's postProcess writes the cell centres into each processor's TIME (C).

    scripts/near_hull_profiles.py /tmp/packice-record/refined/case 6 \\
        /tmp/packice-record/refined/held_U1.304 --speed 1.304 \\
        --png docs/figures/near_hull_profiles_refined_held.png
"""

import argparse
import csv
import pathlib
import re
import subprocess
import sys
import tempfile

import numpy as np

STATIONS_M = [2.0, 3.0, 3.6, 3.9]  # x from the AP
HALF_BEAM_M = 0.36


def internal_field(path, components):
    """A binary or ASCII OpenFOAM volField's internal values."""
    raw = path.read_bytes()
    m = re.search(rb"internalField\s+nonuniform\s+List<\w+>\s*\n?(\d+)\s*\(", raw)
    if not m:
        sys.exit(f"error: {path} has no nonuniform internalField")
    n, start = int(m.group(1)), m.end()
    if re.search(rb"format\s+binary", raw[:start]):
        values = np.frombuffer(raw[start:start + 8 * n * components], dtype="<f8")
    else:
        body = raw[start:].split(b")\n;", 1)[0].replace(b"(", b" ").replace(b")", b" ")
        values = np.array(body.split(), dtype=float)[: n * components]
    return values.reshape(n, components) if components > 1 else values


def processor_cells(case, proc, time):
    """Cell centres and fields of one processor's TIME (cell centres written if missing)."""
    pdir = case / proc
    tdir = pdir / time
    if not (tdir / "C").exists():
        with tempfile.TemporaryDirectory() as tmp:
            tmp = pathlib.Path(tmp)
            (tmp / "constant").symlink_to(pdir / "constant")
            (tmp / "system").symlink_to(case / "system")
            (tmp / time).symlink_to(tdir)
            subprocess.run(["postProcess", "-func", "writeCellCentres", "-time", time],
                           cwd=tmp, check=True, stdout=subprocess.DEVNULL)
    return {
        "C": internal_field(tdir / "C", 3),
        "U": internal_field(tdir / "U", 3),
        "alpha": internal_field(tdir / "alpha.water", 1),
        "nut": internal_field(tdir / "nut", 1),
        "type": internal_field(tdir / "cellTypes", 1),
    }


def travel_at(out, time):
    """The hull's travel at `time` from packice's time series in `out` (bow_x_m)."""
    series = next(pathlib.Path(out).glob("timeseries_U*.csv"))
    rows = list(csv.DictReader(open(series)))
    t = [float(r["t_s"]) for r in rows]
    bow = [float(r["bow_x_m"]) for r in rows]
    # The first row is one step after t = 0, where the ramp has barely moved the hull.
    return np.interp(float(time), t, bow) - bow[0]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("case")
    ap.add_argument("time")
    ap.add_argument("out", help="packice's output folder of the run")
    ap.add_argument("--speed", type=float, required=True)
    ap.add_argument("--travel", type=float,
                    help="the hull's travel at TIME, m, for a run whose time series is not "
                         "written yet [read from OUT]")
    ap.add_argument("--png")
    a = ap.parse_args()
    case = pathlib.Path(a.case)
    procs = sorted(p.name for p in case.glob("processor*"))
    if not procs:
        sys.exit(f"error: {case} has no processor folders")
    parts = [processor_cells(case, p, a.time) for p in procs]
    cells = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    travel = a.travel if a.travel is not None else travel_at(a.out, a.time)
    live = cells["type"] == 0  # calculated cells, not holes or interpolated fringes
    C = cells["C"]
    profiles = {}
    for xs in STATIONS_M:
        for off in (0.02, 0.09):
            y = HALF_BEAM_M + off
            # The cells about the point: within 2 x 1.25 cm (refined), else 5 x 3 cm (coarse).
            for dx, dy in ((0.02, 0.0125), (0.05, 0.03)):
                sel = live & (abs(C[:, 0] - xs - travel) < dx) & (abs(C[:, 1] - y) < dy) \
                    & (C[:, 2] > -0.2) & (C[:, 2] < 0.05)
                if sel.any():
                    break
            z = np.round(C[sel, 2], 3)
            levels = sorted(set(z))
            profiles[(xs, off)] = [
                (zz, cells["U"][sel][z == zz, 0].mean() / a.speed,
                 cells["alpha"][sel][z == zz].mean(), cells["nut"][sel][z == zz].mean())
                for zz in levels
            ]
            print(f"x {xs} m from the AP, {off * 100:.0f} cm off the side:")
            for zz, u, al, nut in profiles[(xs, off)]:
                print(f"  z {zz * 100:+6.1f} cm  u/U {u:+.2f}  alpha {al:.2f}  nut {nut:.2e} m2/s")
    if a.png:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
        fig, axes = plt.subplots(2, len(STATIONS_M), figsize=(12, 7), sharey=True)
        for k, xs in enumerate(STATIONS_M):
            for off, style in ((0.02, "-"), (0.09, "--")):
                rows = profiles[(xs, off)]
                if not rows:
                    continue
                z = [r[0] * 100 for r in rows]
                axes[0, k].plot([r[1] for r in rows], z, style, label=f"{off * 100:.0f} cm off")
                axes[1, k].semilogx([r[3] for r in rows], z, style, label=f"{off * 100:.0f} cm off")
            axes[0, k].set_title(f"x = {xs} m from the AP")
            axes[0, k].set_xlabel("u/U (tank frame)")
            axes[1, k].set_xlabel("nut (m²/s)")
            axes[1, k].axvline(1.0e-6, color="grey", lw=0.8)
            for ax in axes[:, k]:
                ax.axhline(0, color="grey", lw=0.8)
                ax.grid(alpha=0.3)
        axes[0, 0].set_ylabel("z (cm, calm level 0)")
        axes[1, 0].set_ylabel("z (cm, calm level 0)")
        axes[0, 0].legend(fontsize=8)
        fig.suptitle(f"The CFD's water beside the hull at t = {a.time} s ({case})", fontsize=10)
        fig.tight_layout()
        fig.savefig(a.png, dpi=90)
        print(f"wrote {a.png}")


if __name__ == "__main__":
    main()
