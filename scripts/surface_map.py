#!/usr/bin/env python3
"""Maps of the free surface that recorded flows give the floes, one above the other on one
colour scale: each recording's (packice's `flow_U*.json` or `.json.gz`) surface height on its
ship-frame grid, a mirrored (half-domain) recording drawn on both sides of the centreline.
Nodes without water are blank.

    cargo run --release --example wave_making_flow -- 1.304 /tmp/dawson/flow_U1.304.json
    scripts/surface_map.py /tmp/dawson/flow_U1.304.json assets/flows/refined-held/flow_U1.304.json.gz \
        --label "wave-making (Dawson),refined CFD held" --png docs/figures/surface_dawson_refined_U1.304.png
"""

import argparse
import gzip
import json
import sys


def load(path):
    opener = gzip.open if path.endswith(".gz") else open
    with opener(path, "rt") as f:
        return json.load(f)


def surface(recording):
    """(x nodes, y nodes, heights in mm row-major in x, None where no water), mirrored if the
    recording is."""
    g = recording["grid"]
    nx, ny = g["nx"], g["ny"]
    xs = [g["x0"] + i * g["step"] for i in range(nx)]
    ys = [g["y0"] + j * g["step"] for j in range(ny)]
    rows = []
    for j in range(ny):
        row = []
        for i in range(nx):
            k = j * nx + i
            z, v = recording["surface_z"][k], recording["velocity"][k]
            row.append(None if z is None or v is None else 1000.0 * z)
        rows.append(row)
    if recording.get("mirrored"):
        # y < 0 is the mirror image of y > 0 (rows the grid has there hold no samples).
        half = [j for j, y in enumerate(ys) if y >= -1e-9]
        above = [j for j in half if ys[j] > 1e-9]
        rows = [rows[j] for j in reversed(above)] + [rows[j] for j in half]
        ys = [-ys[j] for j in reversed(above)] + [ys[j] for j in half]
    return xs, ys, rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("recordings", nargs="+")
    ap.add_argument("--label", help="comma-separated names, one per recording")
    ap.add_argument("--limit-mm", type=float, default=40.0, help="colour scale's end, mm (default 40)")
    ap.add_argument("--png", required=True)
    args = ap.parse_args(argv)
    labels = args.label.split(",") if args.label else args.recordings
    if len(labels) != len(args.recordings):
        sys.exit(f"{len(labels)} labels for {len(args.recordings)} recordings")

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    fig, axes = plt.subplots(len(args.recordings), 1, figsize=(11, 3.2 * len(args.recordings)), squeeze=False)
    for ax, path, label in zip(axes[:, 0], args.recordings, labels):
        r = load(path)
        xs, ys, rows = surface(r)
        z = np.array([[np.nan if v is None else v for v in row] for row in rows])
        mesh = ax.pcolormesh(xs, ys, z, vmin=-args.limit_mm, vmax=args.limit_mm, cmap="RdBu_r", shading="nearest")
        ax.set_aspect("equal")
        ax.set_title(f"{label}: {r['speed_mps']} m/s, {r['below_surface_m'] * 1000:.1f} mm deep")
        ax.set_xlabel("x from the AP (m)")
        ax.set_ylabel("y (m)")
        fig.colorbar(mesh, ax=ax, label="surface height (mm)")
    fig.tight_layout()
    fig.savefig(args.png, dpi=90)
    print(f"wrote {args.png}")


if __name__ == "__main__":
    main()
